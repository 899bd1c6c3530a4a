"""The Python API: what the operators, the batch script and your own scripts call.

>>> from bl_ext.user_default.mocapseg.mocapseg_addon import api
>>> seg = api.segment(bpy.context.object)           # core.Segmentation
>>> api.write_markers(bpy.context.scene, seg)        # one marker per boundary
>>> actions = api.split(bpy.context.object, seg)     # one action per primitive

Every function raises :class:`ActionError` (a ``ValueError``) with a message
meant for the user, before changing anything.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Generator, Sequence

import bpy

from .. import core
from . import markers, pose_features
from . import split as split_module
from .action_io import ActionError
from .steps import drain

__all__ = [
    "ActionError", "clear_markers", "group", "marker_boundaries", "scene_fps", "segment", "segment_steps", "split",
    "split_steps", "write_markers",
]

#: the scene's ID property listing every marker this add-on made, with pointers to its take's armature and action
MARKER_RECORDS = markers.RECORDS
#: the number of the first marker: each marker is numbered as the segment it starts (and the action Split makes
#: of it), and the first segment starts with the take, at no marker
FIRST_MARKER = 2


def scene_fps(scene: bpy.types.Scene) -> float:
    """The scene's real frame rate (``render.fps / render.fps_base``)."""
    return scene.render.fps / scene.render.fps_base


def segment(
    obj: bpy.types.Object,
    settings: core.Settings | None = None,
    *,
    bones: str = "ALL",
    include_root_location: bool = False,
    fps: float = 0.0,
    scene: bpy.types.Scene | None = None,
    **overrides: object,
) -> core.Segmentation:
    """Segment the action of armature ``obj``; ``boundary_frames`` in scene frames, ``boundaries`` in rows.

    ``settings`` (default :class:`core.Settings`) with any field replaced by a
    keyword of the same name.  ``bones`` is ``"ALL"`` or ``"SELECTED"``;
    ``fps`` of 0 takes the scene's frame rate, and a negative or NaN one is an error.
    """
    return drain(segment_steps(obj, settings, bones=bones, include_root_location=include_root_location, fps=fps,
                               scene=scene, **overrides))  # fmt: skip


def segment_steps(
    obj: bpy.types.Object,
    settings: core.Settings | None = None,
    *,
    bones: str = "ALL",
    include_root_location: bool = False,
    fps: float = 0.0,
    scene: bpy.types.Scene | None = None,
    **overrides: object,
) -> Generator[tuple[int, int], None, core.Segmentation]:
    """:func:`segment` in steps (one per bone read, then the segmentation): yields ``(done, total)``.

    Nothing in the scene changes, so closing it between steps (Esc) leaves
    everything as it was.
    """
    try:
        settings = (settings or core.Settings()).replace(**overrides)
    except (TypeError, ValueError) as exc:
        raise ActionError(str(exc)) from None
    if not math.isfinite(fps) or fps < 0:
        raise ActionError(f"fps must be 0 (the scene's rate) or a positive number, got {fps}")
    start = time.perf_counter()
    reading = pose_features.read_steps(
        obj, bones=bones, representation=settings.representation, include_root_location=include_root_location
    )
    while True:
        try:
            done, total = next(reading)
        except StopIteration as finished:
            take = finished.value
            break
        yield done, total + 1
    read_s = time.perf_counter() - start
    yield total, total + 1
    return _segment_take(take, fps or scene_fps(scene or bpy.context.scene), settings, read_s)


def _segment_take(take: pose_features.Take, rate: float, settings: core.Settings, read_s: float) -> core.Segmentation:
    """The segmentation of features read from an armature, in its frames, with the reading's time."""
    try:
        seg = core.segment(take.features, rate, settings, heading=take.heading, mirror=take.mirror)
    except ValueError as exc:
        raise ActionError(str(exc)) from None
    timings = {"read": read_s, **seg.timings, "total": seg.timings["total"] + read_s}
    return dataclasses.replace(seg, first_frame=take.first_frame, timings=timings)


def group(
    objs: Sequence[bpy.types.Object],
    settings: core.Settings | None = None,
    *,
    bones: str = "ALL",
    include_root_location: bool = False,
    fps: float = 0.0,
    scene: bpy.types.Scene | None = None,
    **overrides: object,
) -> list[core.Segmentation]:
    """Segment every armature of ``objs`` and give their primitives one set of kinds (:func:`core.group`):
    the same reach in two takes gets the same kind.  The armatures must read the same bones (one skeleton; in
    any order): another skeleton is refused, as its columns hold other rotations.

    At the repetition level the repetitions are then found from those kinds.
    """
    try:
        settings = (settings or core.Settings()).replace(**overrides)
    except (TypeError, ValueError) as exc:
        raise ActionError(str(exc)) from None
    if not objs:
        raise ActionError("no armatures to group")
    read = [drain(pose_features.read_steps(obj, bones=bones, representation=settings.representation,
                                           include_root_location=include_root_location)) for obj in objs]  # fmt: skip
    first = read[0].columns
    rate = fps or scene_fps(scene or bpy.context.scene)
    takes = []
    for obj, take in zip(objs, read, strict=True):
        if set(take.columns) != set(first):
            raise ActionError(f"these takes cannot be grouped: {_other_skeleton(objs[0], first, obj, take.columns)}")
        if take.columns != first:  # the same bones in another order: read in the first take's
            take = dataclasses.replace(take, features=take.features[:, core.grouping.in_order(take.columns, first)],
                                       columns=first)  # fmt: skip
        takes.append((take.features, _segment_take(take, rate, settings.replace(level="primitive"), 0.0)))
    try:
        found = core.group(takes)
    except ValueError as exc:
        raise ActionError(f"these takes cannot be grouped: {exc}") from None
    return core.grouping.grouped([seg for _, seg in takes], found, settings.level)


def _other_skeleton(a: bpy.types.Object, mine: tuple, b: bpy.types.Object, theirs: tuple) -> str:
    """What tells two armatures' columns apart: the bones (or, with the same bones, the channels) only one reads."""

    def only(x: tuple, y: tuple) -> str:
        bones, columns = {bone for bone, _ in y}, set(y)
        names = list(dict.fromkeys(bone for bone, _ in x if bone not in bones))
        if not names:
            names = [f"{bone} {channel}" for bone, channel in x if (bone, channel) not in columns]
        shown = ", ".join(repr(n) for n in names[:3])
        return (shown + (f" and {len(names) - 3} more" if len(names) > 3 else "")) if names else "nothing"

    return (f"'{a.name}' reads {only(mine, theirs)} that '{b.name}' does not, and '{b.name}' reads "
            f"{only(theirs, mine)} that '{a.name}' does not: group the takes of one skeleton, or read only the "
            "bones they share (Bones: Selected)")  # fmt: skip


def clear_markers(scene: bpy.types.Scene, obj: bpy.types.Object | None = None) -> int:
    """Remove the markers this add-on made (for ``obj``'s take only, when given); return how many.

    A marker the user renamed or moved is theirs now and stays.
    """
    return markers.clear(scene, markers.take_of(obj) if obj is not None else None)


def write_markers(
    scene: bpy.types.Scene, segmentation: core.Segmentation, prefix: str = "prim_", obj: bpy.types.Object | None = None
) -> list[bpy.types.TimelineMarker]:
    """Replace the markers of ``obj``'s take (default: the active object's) with one per boundary.

    Named ``prefix`` + the number of the segment the marker starts + that segment's kind (``prim_004_k2``
    starts the fourth segment, the action Split names ``…_prim004_k2``; the first segment starts with the take
    and has no marker), and at the repetition level its repetition's number in its bout (``prim_004_k1_r3``);
    other takes' markers and the user's own stay.
    """
    obj = obj if obj is not None else bpy.context.active_object
    return markers.write(scene, segmentation.boundary_frames.tolist(), prefix, markers.take_of(obj),
                         marker_labels(segmentation), first_number=FIRST_MARKER,
                         level=segmentation.level)  # fmt: skip


def marker_labels(seg: core.Segmentation) -> list[str]:
    """What each boundary's marker says after its number: the kind of the segment it starts, and that
    segment's repetition number when it is a repetition of a bout."""
    kinds, numbers = seg.kinds[1:].tolist(), seg.repetitions[1:].tolist()
    repeated = seg.level == "repetition"
    return [f"_k{k}" + (f"_r{n}" if repeated and n else "") for k, n in zip(kinds, numbers, strict=True)]


def marker_boundaries(scene: bpy.types.Scene, obj: bpy.types.Object, prefix: str = "prim_") -> list[int]:
    """Frames Split cuts ``obj``'s take at: its own markers and the user's ``prefix`` ones inside its range, sorted.

    Includes markers the user added or moved, so a split follows the
    animator's corrections; markers made for another take are not used, and
    when only such markers lie in the range this is an error naming that take.
    """
    action = obj.animation_data.action if obj and obj.animation_data else None
    if action is None:
        raise ActionError("no action to split")
    first, last = pose_features.rotation_span(obj)
    return markers.cuts(scene, markers.take_of(obj), prefix, first, last)


def split(
    obj: bpy.types.Object,
    boundaries: core.Segmentation | Sequence[int],
    *,
    name_template: str = "{action}_prim{index:03d}_k{kind}",
    start_at_one: bool = False,
    nla: bool = False,
    kinds_from: core.Segmentation | None = None,
    progress: Callable[[int, int], None] | None = None,
    in_place: bool = True,
) -> split_module.Primitives:
    """One new action per primitive of ``obj``'s action, cut at ``boundaries`` (frames or a Segmentation).

    Cut at a Segmentation, the names carry each piece's kind (``{kind}``, and ``{repetition}``), and at the
    repetition level every loop is a cyclic action over its own frames, with ``in_place`` its root's travel
    over it taken out so it repeats on the spot (the source keeps it); cut at frames, the kind is ``x``, but
    with ``kinds_from`` (the detection the frames were edited from: markers the user added, moved or removed)
    a piece that is one of its segments keeps that segment's kind, repetition and loop, and a piece inside
    one of them its kind and repetition (a part of a loop is no loop).

    Each primitive is a copy of the source trimmed to its frames (modifiers,
    mute, groups, easing, keyframe types and slots come along), with a fake
    user; consecutive primitives share their boundary frame.  With ``nla``
    they are also laid out as strips of one NLA track at their original
    frames.  Running it again on the same source replaces what it made
    before.  The result's ``shortened`` says whether the source's name was
    shortened for the names to fit.  ``progress(done, total)`` follows each
    primitive.
    """
    return drain(split_steps(obj, boundaries, name_template=name_template, start_at_one=start_at_one, nla=nla,
                             kinds_from=kinds_from, in_place=in_place), progress)  # fmt: skip


def _about(seg: core.Segmentation, pieces: Sequence[tuple[int, int]] | None = None) -> list[dict]:
    """Per piece (default: ``seg``'s segments) its kind, repetition number and whether it is a loop, from
    ``seg``: a piece that is one of its segments is that segment; a piece inside one is that segment's part (its
    kind and repetition, no loop); any other piece (over a cut the user removed) is of no known kind."""
    loops = [loop and seg.level == "repetition" for loop in seg.loops.tolist()]
    rows = list(zip(seg.segment_frames, seg.kinds.tolist(), seg.repetitions.tolist(), loops, strict=True))
    if pieces is None:
        return [{"kind": k, "repetition": r, "loop": loop} for _, k, r, loop in rows]
    exact = {span: (k, r, loop) for span, k, r, loop in rows}
    about = []
    for a, b in pieces:
        if (a, b) in exact:
            k, r, loop = exact[(a, b)]
            about.append({"kind": k, "repetition": r, "loop": loop})
            continue
        inside = next(((k, r) for (s, e), k, r, _ in rows if s <= a and b <= e), None)
        about.append(split_module.UNKNOWN if inside is None else {"kind": inside[0], "repetition": inside[1],
                                                                   "loop": False})  # fmt: skip
    return about


def split_steps(
    obj: bpy.types.Object,
    boundaries: core.Segmentation | Sequence[int],
    *,
    name_template: str = "{action}_prim{index:03d}_k{kind}",
    start_at_one: bool = False,
    nla: bool = False,
    kinds_from: core.Segmentation | None = None,
    in_place: bool = True,
) -> Generator[tuple[int, int], None, split_module.Primitives]:
    """:func:`split` one primitive per step: yields ``(done, total)``, returns the primitives.

    Closing it before the end (a cancel) removes what it made and leaves an
    earlier split of the same source as it was.
    """
    # the frames segmented: what the bones' rotation curves span (a stray key elsewhere does not stretch it)
    first, last = pose_features.rotation_span(obj)
    about = None
    if isinstance(boundaries, core.Segmentation):
        frames = boundaries.boundary_frames.tolist()
        about = _about(boundaries)
    else:
        frames = list(boundaries)
        if kinds_from is not None:
            about = _about(kinds_from, split_module.pieces(frames, first, last))
    return split_module.steps(obj, frames, first=first, last=last, name_template=name_template,
                              start_at_one=start_at_one, nla=nla, about=about, in_place=in_place)  # fmt: skip
