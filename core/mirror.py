"""The left-right mirror of a pose: what a movement done on the other side looks like, column by column.

A twist to the left and one to the right, a left knee raised and then the
right: the repetition people count is one side, and the next is its mirror.
Read as a pose, the two sides lie far apart; mirrored, one lies on the other.

A bone's mirror is the bone whose name swaps a side token (``LeftArm`` and
``RightArm``, ``LHipJoint`` and ``RHipJoint``, ``lfemur`` and ``rfemur``,
``hand.L`` and ``hand.R``), when the take has it; a bone without one (a
spine, the head) is its own mirror.  The mirror of a rotation about the
bone's own axes is Blender's *Paste Flipped* rule, which assumes what a
symmetric skeleton gives: a quaternion keeps ``w`` and ``x`` and negates
``y`` and ``z``, an Euler rotation keeps ``x`` and negates the others, and a
location negates ``x``.  It holds for CMU's ASF axes and for the bones
Blender's BVH importer makes: read as the pipeline reads them, the jumping
jacks, squats, arm circles and jogs of ``cmu_exercises`` lie 0.12-0.62 of
the unrelated distance from their own mirrors, the twists, toe touches and
knee raises 0.99-1.61 (bench/periods.py), and mirrored across another plane
the jumping jacks lie far from theirs (tests/core/test_periods.py).  A root's
rotation turns with the heading, and a body facing off the mirror's plane
mirrors to another heading: read the mirror with the heading left out
(``core.segment(..., heading=..., mirror=...)``).
"""

from __future__ import annotations

import re
from collections.abc import Sequence

import numpy as np

#: side tokens, each with its counterpart: whole words first, then a single letter at the start or the end
_WORDS = (("Left", "Right"), ("left", "right"), ("LEFT", "RIGHT"))
_LETTER_START = re.compile(r"^([LRlr])(?=[A-Za-z_.\- ])")
_LETTER_END = re.compile(r"(?<=[_.\- ])([LRlr])$")
_SWAP = {"L": "R", "R": "L", "l": "r", "r": "l"}
#: the sign a channel takes in the mirror, by its last word (rotations about the bone's axes; locations)
_SIGNS = {"w": 1.0, "x": 1.0, "y": -1.0, "z": -1.0}
_LOCATION_SIGNS = {"x": -1.0, "y": 1.0, "z": 1.0}


def counterparts(name: str) -> list[str]:
    """The names ``name`` could have on the other side (the caller keeps those that exist)."""
    out = []
    for left, right in _WORDS:
        for a, b in ((left, right), (right, left)):
            if a in name:
                out.append(name.replace(a, b))
    for pattern in (_LETTER_START, _LETTER_END):
        m = pattern.search(name)
        if m:
            out.append(name[: m.start()] + _SWAP[m.group(1)] + name[m.end() :])
    return out


def flipped(names: Sequence[str]) -> dict[str, str]:
    """Each of ``names`` and its mirror among them (itself when none is there)."""
    there = set(names)
    return {n: next((c for c in counterparts(n) if c in there and c != n), n) for n in names}


def of_columns(columns: Sequence[tuple[str, str]]) -> tuple[np.ndarray, np.ndarray] | None:
    """The mirror of feature columns named ``(bone, channel)``: the column each mirrored column reads and
    its sign, or None when no bone of them has a mirror (a skeleton with no sides is its own mirror)."""
    bones = flipped([bone for bone, _ in columns])
    if all(bones[b] == b for b in bones):
        return None
    at = {column: i for i, column in enumerate(columns)}
    source = np.empty(len(columns), dtype=np.int64)
    sign = np.empty(len(columns))
    for i, (bone, channel) in enumerate(columns):
        j = at.get((bones[bone], channel))
        if j is None:  # the other side lacks this channel: the column mirrors itself
            j = i
        axis = channel.split()[-1]
        source[i] = j
        sign[i] = (_LOCATION_SIGNS if channel.startswith("location") else _SIGNS).get(axis, 1.0)
    return source, sign


def apply(X: np.ndarray, mirror: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """Rows ``X`` mirrored: column i of the result is ``sign[i]`` times column ``source[i]`` of ``X``."""
    source, sign = mirror
    return X[:, source] * sign
