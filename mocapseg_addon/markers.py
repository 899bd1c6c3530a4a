"""Timeline markers per take: each marker the add-on makes is recorded with the armature and action it is for.

Markers belong to the scene, and a scene can hold several takes.  The
record (a list on the scene: name, frame, and pointers to the armature and
the action, ID properties that Blender keeps pointing at the same data-blocks
across renames and saving) lets Detect replace only its own take's markers,
lets Split tell a take's markers from another's, and lets the user's own
markers (and ours they moved or renamed: theirs now) stay untouched.  A take
is its armature and action as data-blocks, so renaming either, duplicating
a take or importing a file twice never mixes two takes.

Markers have no identity of their own: two takes' markers may share a name
and a frame, and are then told apart by how many of each the record holds.
"""

from __future__ import annotations

import json
from collections import Counter

import bpy

from .action_io import ActionError

#: the scene's ID property holding the marker records
RECORDS = "mocapseg_marker_records"
#: the record of earlier versions (a JSON string naming armature and action), converted when first written
LEGACY_RECORD = "mocapseg_markers"
#: bytes a marker name may hold (every version), and an ID name such as an action's (255 from Blender 5.0)
MARKER_NAME_LIMIT = 63
ID_NAME_LIMIT = 255 if bpy.app.version >= (5, 0, 0) else 63

Take = tuple[bpy.types.Object | None, bpy.types.Action | None]
Record = dict  # name, frame, armature, action, level


def take_of(obj: bpy.types.Object | None) -> Take:
    """The (armature, action) a marker is made for."""
    action = obj.animation_data.action if obj is not None and obj.animation_data else None
    return obj, action


def describe(take: Take) -> str:
    armature, action = take
    return f"'{armature.name if armature else '(deleted)'}' ('{action.name if action else 'no action'}')"


def _owner(record: Record) -> Take:
    return record.get("armature"), record.get("action")


def load(scene: bpy.types.Scene) -> list[Record]:
    """The records, with an earlier version's (owners by name) read as pointing at what holds those names."""
    legacy = scene.get(LEGACY_RECORD)
    if legacy is not None:
        entries = json.loads(legacy) if isinstance(legacy, str) else [(n, f, "", "") for n, f in legacy.items()]
        return [{"name": str(n), "frame": int(f), "armature": bpy.data.objects.get(a or ""),
                 "action": bpy.data.actions.get(c or "")} for n, f, a, c in entries]  # fmt: skip
    return [dict(r) for r in scene.get(RECORDS, [])]


def save(scene: bpy.types.Scene, records: list[Record]) -> None:
    if LEGACY_RECORD in scene:
        del scene[LEGACY_RECORD]
    if records:
        scene[RECORDS] = [{k: v for k, v in r.items() if v is not None} for r in records]
    elif RECORDS in scene:
        del scene[RECORDS]


def has_markers(scene: bpy.types.Scene) -> bool:
    """Whether the add-on recorded any marker in ``scene`` (cheap: for polls)."""
    return bool(scene.get(RECORDS)) or scene.get(LEGACY_RECORD) is not None


def check_prefix(prefix: str, count: int, label: str = "") -> None:
    """Refuse a prefix that is empty or would make names longer than Blender keeps (with the longest label)."""
    if not prefix:
        raise ActionError("the marker prefix is empty: Split would take every marker in the scene for a cut")
    longest = f"{prefix}{max(count, 1):03d}{label}"
    if len(longest.encode()) > MARKER_NAME_LIMIT:
        raise ActionError(
            f"the marker prefix is {len(prefix.encode())} bytes; with its number a marker name must fit in "
            f"{MARKER_NAME_LIMIT} bytes"
        )


def check_names(prefix: str, labels: list[str], first_number: int = 1) -> None:
    """Refuse a prefix that cannot name one marker per label, numbered from ``first_number`` (see
    :func:`check_prefix`)."""
    check_prefix(prefix, len(labels) + first_number - 1, max(labels, key=lambda x: len(x.encode()), default=""))


def _mine(record: Record, take: Take | None) -> bool:
    return take is None or _owner(record) == take


def _without(scene: bpy.types.Scene, records: list[Record], take: Take | None) -> tuple[list[Record], int]:
    """``records`` but ``take``'s (every take's when None), whose markers still as made are removed from the
    scene: as many of each name and frame as were made for it.  Returns the records left and how many went."""
    wanted = Counter((r["name"], r["frame"]) for r in records if _mine(r, take))
    removed = 0
    for marker in list(scene.timeline_markers):
        key = (marker.name, marker.frame)
        if wanted[key] > 0:
            wanted[key] -= 1
            scene.timeline_markers.remove(marker)
            removed += 1
    return [r for r in records if not _mine(r, take)], removed


def clear(scene: bpy.types.Scene, take: Take | None = None) -> int:
    """Remove the markers made for ``take`` (every take's when None), those still as made; return how many."""
    records, removed = _without(scene, load(scene), take)
    save(scene, records)
    return removed


def write(scene: bpy.types.Scene, frames: list[int], prefix: str, take: Take, labels: list[str] | None = None,
          first_number: int = 1, level: str | None = None) -> list:  # fmt: skip
    """Replace ``take``'s markers with one per frame, named ``prefix`` + number from ``first_number`` (+ its
    label, when given), recorded as cuts at ``level`` (what Split checks it is asked for)."""
    labels = labels or [""] * len(frames)
    check_names(prefix, labels, first_number)
    records, _ = _without(scene, load(scene), take)
    made = []
    for i, (frame, label) in enumerate(zip(frames, labels, strict=True), start=first_number):
        name = f"{prefix}{i:03d}{label}"
        made.append(scene.timeline_markers.new(name, frame=int(frame)))
        records.append({"name": name, "frame": int(frame), "armature": take[0], "action": take[1], "level": level})
    save(scene, records)
    return made


def level_of(scene: bpy.types.Scene, take: Take) -> str | None:
    """The level ``take``'s markers were made at (:func:`write`), or None when none of its markers says."""
    levels = {r.get("level") for r in load(scene) if _owner(r) == take} - {None}
    return levels.pop() if len(levels) == 1 else None


def cuts(scene: bpy.types.Scene, take: Take, prefix: str, first: int, last: int) -> list[int]:
    """The frames Split cuts ``take`` at: its own markers, and the user's prefixed ones strictly inside the range.

    Markers made for another take are not this take's cuts; when they are
    all there is in the range, the user is told whose they are.
    """
    check_prefix(prefix, 1)
    owners: dict[tuple[str, int], list[Take]] = {}
    for r in load(scene):
        owners.setdefault((r["name"], r["frame"]), []).append(_owner(r))
    mine, others = set(), {}
    for marker in scene.timeline_markers:
        if not (first < marker.frame < last):
            continue
        made_for = owners.get((marker.name, marker.frame), [])
        if take in made_for:
            mine.add(marker.frame)
        elif not any(a is not None or c is not None for a, c in made_for):
            if marker.name.startswith(prefix):  # the user's own, one of ours they moved, or an unowned old one
                mine.add(marker.frame)
        else:
            for owner in made_for:
                others[describe(owner)] = owner
    if not mine and others:
        raise ActionError(
            f"the {prefix} markers in this take's range were made for {', '.join(sorted(others))}, not for "
            f"{describe(take)}: run Detect on this armature first"
        )
    return sorted(mine)
