"""Timeline markers per take: each marker the add-on makes is recorded with the armature and action it is for.

Markers belong to the scene, and a scene can hold several takes.  The
record (one JSON string on the scene: name, frame, armature, action per
marker) lets Detect replace only its own take's markers, lets Split tell a
take's markers from another's, and lets the user's own markers (and ours
they moved or renamed: theirs now) stay untouched.
"""

import json

import bpy

from .action_io import ActionError

#: the scene's ID property holding the record
RECORD = "mocapseg_markers"
#: bytes a marker name may hold (every version), and an ID name such as an action's (255 from Blender 5.0)
MARKER_NAME_LIMIT = 63
ID_NAME_LIMIT = 255 if bpy.app.version >= (5, 0, 0) else 63

Entry = tuple[str, int, str, str]  # name, frame, armature, action


def take_of(obj: bpy.types.Object) -> tuple[str, str]:
    """The (armature, action) a marker is made for."""
    action = obj.animation_data.action if obj is not None and obj.animation_data else None
    return obj.name if obj is not None else "", action.name if action is not None else ""


def load(scene: bpy.types.Scene) -> list[Entry]:
    value = scene.get(RECORD)
    if value is None:
        return []
    if isinstance(value, str):
        return [(str(n), int(f), str(a), str(c)) for n, f, a, c in json.loads(value)]
    return [(str(n), int(f), "", "") for n, f in value.items()]  # the record before takes had owners


def save(scene: bpy.types.Scene, entries: list[Entry]) -> None:
    if entries:
        scene[RECORD] = json.dumps(entries)
    elif RECORD in scene:
        del scene[RECORD]


def check_prefix(prefix: str, count: int) -> None:
    """Refuse a prefix that is empty or would make names longer than Blender keeps."""
    if not prefix:
        raise ActionError("the marker prefix is empty: Split would take every marker in the scene for a cut")
    longest = f"{prefix}{max(count, 1):03d}"
    if len(longest.encode()) > MARKER_NAME_LIMIT:
        raise ActionError(
            f"the marker prefix is {len(prefix.encode())} bytes; with its number a marker name must fit in "
            f"{MARKER_NAME_LIMIT} bytes"
        )


def clear(scene: bpy.types.Scene, take: tuple[str, str] | None = None) -> int:
    """Remove the markers made for ``take`` (every take's when None), if still as made; return how many."""
    entries = load(scene)
    doomed = [e for e in entries if take is None or (e[2], e[3]) == take]
    remaining = [e for e in entries if e not in doomed]
    wanted = {(n, f) for n, f, _, _ in doomed}
    removed = 0
    for marker in list(scene.timeline_markers):
        if (marker.name, marker.frame) in wanted:
            wanted.discard((marker.name, marker.frame))
            scene.timeline_markers.remove(marker)
            removed += 1
    save(scene, remaining)
    return removed


def write(scene: bpy.types.Scene, frames: list[int], prefix: str, take: tuple[str, str]) -> list:
    """Replace ``take``'s markers with one per frame, named ``prefix`` + number."""
    check_prefix(prefix, len(frames))
    clear(scene, take)
    entries = load(scene)
    made = []
    for i, frame in enumerate(frames, start=1):
        name = f"{prefix}{i:03d}"
        made.append(scene.timeline_markers.new(name, frame=int(frame)))
        entries.append((name, int(frame), *take))
    save(scene, entries)
    return made


def cuts(scene: bpy.types.Scene, take: tuple[str, str], prefix: str, first: int, last: int) -> list[int]:
    """The frames Split cuts ``take`` at: its own markers, and the user's prefixed ones strictly inside the range.

    Markers made for another take are not this take's cuts; when they are
    all there is in the range, the user is told whose they are.
    """
    check_prefix(prefix, 1)
    entries = load(scene)
    owners = {(n, f): (a, c) for n, f, a, c in entries}
    mine, others = set(), set()
    for marker in scene.timeline_markers:
        if not (first < marker.frame < last):
            continue
        owner = owners.get((marker.name, marker.frame))
        if owner == take:
            mine.add(marker.frame)
        elif owner in (None, ("", "")):
            if marker.name.startswith(prefix):  # the user's own, one of ours they moved, or an unowned old one
                mine.add(marker.frame)
        else:
            others.add(owner)
    if not mine and others:
        names = ", ".join(f"'{a}' ('{c}')" for a, c in sorted(others))
        raise ActionError(
            f"the {prefix} markers in this take's range were made for {names}, not for '{take[0]}' "
            f"('{take[1]}'): run Detect on this armature first"
        )
    return sorted(mine)
