"""Cycles inside one movement: a movement that goes round without slowing (stirring a bowl) is cut once a turn.

HCC+ cuts where the body rests or slows down.  A hand that stirs at an even
speed does neither, so a minute of stirring would be one primitive, and the
repetition level would find nothing to repeat.  Inside each stretch between
the rests and stops that HCC+ leaves nearly whole (fewer dips than turns: a
cycle HCC+ already cuts at its slowings keeps those), a turn ends where the
body, having gone far from the pose the stretch started from (:data:`AWAY`),
comes back nearest to it (:data:`RETURN`); a stretch that comes back at
least :data:`MIN_TURNS` - 1 times is cut there, so every turn starts at the
same point of its cycle whatever its tempo.
"""

from __future__ import annotations

import itertools

import numpy as np

#: the shortest turn looked for (seconds)
MIN_PERIOD_S = 0.2
#: a turn ends where the body comes back within this share of the stretch's spread (the root-mean-square
#: distance of its poses from their mean) of the pose the stretch started from ...
RETURN = 0.3
#: ... having gone at least this share of the spread away from it
AWAY = 1.0
#: a stretch is cut into turns only when it holds at least this many ...
MIN_TURNS = 3
#: ... and rests in at most this share of its rows: a hold's noise goes nowhere and comes back all the time
MAX_RESTING = 0.25


def turns(Z: np.ndarray, a: int, b: int, fps: float, resting: np.ndarray) -> list[int]:
    """Rows inside [a, b) where each turn of ``Z`` after the first (which starts at ``a``) starts: where the
    body comes back nearest the stretch's first pose, once it has gone far from it (``resting``: per row of
    ``Z``, whether the body rests there)."""
    Y = Z[a:b]
    n = len(Y)
    shortest = max(2, round(MIN_PERIOD_S * fps))
    if n < MIN_TURNS * shortest or resting[a:b].mean() > MAX_RESTING:
        return []
    spread = float(np.sqrt(((Y - Y.mean(axis=0)) ** 2).sum(axis=1).mean()))
    if spread <= 0:
        return []
    d = np.linalg.norm(Y - Y[0], axis=1) / spread
    out, at = [], 0
    while True:
        far = at + shortest + np.flatnonzero(d[at + shortest :] >= AWAY)
        if far.size == 0:
            break
        near = far[0] + np.flatnonzero(d[far[0] :] <= RETURN)
        if near.size == 0:
            break
        at = int(near[0])
        while at + 1 < n and d[at + 1] < d[at]:  # on to where it comes nearest
            at += 1
        if at >= n - 1:
            break
        out.append(at)
    return [a + t for t in out] if len(out) + 1 >= MIN_TURNS else []


def cut(Z: np.ndarray, fps: float, walls: np.ndarray, dips: np.ndarray, resting: np.ndarray) -> np.ndarray:
    """Rows where a turn starts inside the stretches between ``walls`` (the rests and stops HCC+ cuts at) that
    HCC+ leaves nearly whole: fewer ``dips`` inside than turns (``resting``: per row, whether the body rests
    there), in order."""
    edges = [0, *np.asarray(walls, dtype=np.int64).tolist(), len(Z)]
    out: list[int] = []
    for a, b in itertools.pairwise(edges):
        found = turns(Z, a, b, fps, resting)
        if int(((dips > a) & (dips < b)).sum()) < len(found):
            out += found
    return np.array(out, dtype=np.int64)
