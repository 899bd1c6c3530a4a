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
import itertools
import math
import time
from collections.abc import Callable, Sequence

import bpy

from .. import core
from . import action_io, pose_features
from .action_io import ActionError

__all__ = ["ActionError", "clear_markers", "marker_boundaries", "scene_fps", "segment", "split", "write_markers"]

#: scene property mapping the name of every marker this add-on made to its frame
MARKER_RECORD = "mocapseg_markers"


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
    try:
        settings = (settings or core.Settings()).replace(**overrides)
    except (TypeError, ValueError) as exc:
        raise ActionError(str(exc)) from None
    if not math.isfinite(fps) or fps < 0:
        raise ActionError(f"fps must be 0 (the scene's rate) or a positive number, got {fps}")
    start = time.perf_counter()
    take = pose_features.read(
        obj, bones=bones, representation=settings.representation, include_root_location=include_root_location
    )
    read_s = time.perf_counter() - start
    rate = fps or scene_fps(scene or bpy.context.scene)
    try:
        seg = core.segment(take.features, rate, settings)
    except ValueError as exc:
        raise ActionError(str(exc)) from None
    timings = {"read": read_s, **seg.timings, "total": seg.timings["total"] + read_s}
    return dataclasses.replace(seg, first_frame=take.first_frame, timings=timings)


def _record(scene: bpy.types.Scene) -> set[tuple[str, int]]:
    return {(str(name), int(frame)) for name, frame in scene.get(MARKER_RECORD, {}).items()}


def clear_markers(scene: bpy.types.Scene) -> int:
    """Remove the markers this add-on made (same name and frame as when made); return how many.

    A marker the user renamed or moved is theirs now and stays.
    """
    ours = _record(scene)
    doomed = [m for m in scene.timeline_markers if (m.name, m.frame) in ours]
    for marker in doomed:
        scene.timeline_markers.remove(marker)
    if MARKER_RECORD in scene:
        del scene[MARKER_RECORD]
    return len(doomed)


def write_markers(
    scene: bpy.types.Scene, segmentation: core.Segmentation, prefix: str = "prim_"
) -> list[bpy.types.TimelineMarker]:
    """Replace this add-on's markers with one per boundary, named ``prefix`` + number."""
    wanted = {f"{prefix}{i:03d}": int(f) for i, f in enumerate(segmentation.boundary_frames.tolist(), start=1)}
    clear_markers(scene)
    made = [scene.timeline_markers.new(name, frame=frame) for name, frame in wanted.items()]
    scene[MARKER_RECORD] = wanted
    return made


def marker_boundaries(
    scene: bpy.types.Scene, obj: bpy.types.Object, prefix: str = "prim_"
) -> list[int]:
    """Frames of the markers named with ``prefix`` strictly inside ``obj``'s action range, sorted.

    Includes markers the user added or moved, so a split follows the
    animator's corrections.
    """
    action = obj.animation_data.action if obj and obj.animation_data else None
    if action is None:
        raise ActionError("no action to split")
    first, last = action_io.frame_range(action)
    return sorted({m.frame for m in scene.timeline_markers if m.name.startswith(prefix) and first < m.frame < last})


def _names(template: str, action: str, pieces: Sequence[tuple[int, int]]) -> list[str]:
    try:
        return [template.format(action=action, index=i, start=a, end=b) for i, (a, b) in enumerate(pieces, start=1)]
    except (KeyError, IndexError, ValueError) as exc:
        raise ActionError(f"action name template {template!r} is not valid: {exc}") from None


def split(
    obj: bpy.types.Object,
    boundaries: core.Segmentation | Sequence[int],
    *,
    name_template: str = "{action}_prim{index:03d}",
    start_at_one: bool = False,
    nla: bool = False,
    progress: Callable[[int, int], None] | None = None,
) -> list[bpy.types.Action]:
    """One new action per primitive of ``obj``'s action, cut at ``boundaries`` (frames or a Segmentation).

    Consecutive primitives share their boundary frame, so together they cover
    the take without gaps.  Each action has a fake user and a slot for
    ``obj``; with ``nla`` they are also laid out as strips of a new NLA track
    at their original frames.  The source action is left as it is.
    ``progress(done, total)`` is called after each primitive.
    """
    fcurves = action_io.assigned_fcurves(obj)
    source = obj.animation_data.action
    first, last = action_io.frame_range(source)
    frames = boundaries.boundary_frames.tolist() if isinstance(boundaries, core.Segmentation) else list(boundaries)
    cuts = sorted({int(f) for f in frames if first < f < last})
    edges = [first, *cuts, last]
    pieces = list(itertools.pairwise(edges))
    names = _names(name_template, source.name, pieces)
    blocks = action_io.key_blocks(fcurves)
    if not blocks:
        raise ActionError(f"action '{source.name}' has no keyframes to split")
    made = []
    for name, (a, b) in zip(names, pieces):
        action, slot, channels = action_io.new_action(name, obj)
        shift = 1 - a if start_at_one else 0
        for block in blocks:
            action_io.write_keys(channels, block, a, b, shift)
        made.append((action, slot, a))
        if progress:
            progress(len(made), len(pieces))
    if nla:
        _lay_out_nla(obj, source.name, made)
    return [action for action, _, _ in made]


def _lay_out_nla(obj: bpy.types.Object, source_name: str, made: list[tuple[bpy.types.Action, object, int]]) -> None:
    """One track, a strip per primitive at its original frames."""
    track = obj.animation_data.nla_tracks.new()
    track.name = f"{source_name} primitives"
    for action, slot, start in made:
        strip = track.strips.new(action.name, int(start), action)
        if slot is not None and hasattr(strip, "action_slot"):
            strip.action_slot = slot
