"""The granularity slider: the last detection of each armature, re-cut at once when the panel's
*Granularity* or *Minimum Length* moves, without reading the action or clustering again.

HCC's and HCC+'s levels hold every granularity (``core.hcc.levels``), so a new merge
angle or minimum length is ``Segmentation.at``: a comparison and a pass over
the boundaries.  A cached detection is used only while everything else it
was made from is unchanged (action, bones, features, filter, fps); otherwise
the slider leaves the markers alone until the next Detect.
"""

import bpy

from .. import core
from . import api

#: the panel's options that say how the action is read, beside the ``core.Settings`` fields
READ_NAMES = ("bones", "include_root_location", "fps")

#: armature name -> (what the detection was made from, the detection)
_cache: dict[str, tuple[tuple, core.Segmentation]] = {}


def _key(obj: bpy.types.Object, settings: core.Settings, reading: dict, scene: bpy.types.Scene) -> tuple:
    action = obj.animation_data.action if obj.animation_data else None
    fixed = {k: v for k, v in settings.to_dict().items() if k not in ("merge_angle", "min_length")}
    return (
        action.as_pointer() if action else None,
        action.name if action else None,
        tuple(sorted(fixed.items())),
        tuple(sorted(reading.items())),
        api.scene_fps(scene),
    )


def remember(obj: bpy.types.Object, seg: core.Segmentation, settings: core.Settings, reading: dict,
             scene: bpy.types.Scene) -> None:  # fmt: skip
    _cache[obj.name] = (_key(obj, settings, reading, scene), seg)


def cached(obj: bpy.types.Object | None, settings: core.Settings, reading: dict,
           scene: bpy.types.Scene) -> core.Segmentation | None:  # fmt: skip
    """The armature's last detection if it was made from these settings (granularity aside), else None."""
    if obj is None or obj.name not in _cache:
        return None
    key, seg = _cache[obj.name]
    if key != _key(obj, settings, reading, scene):
        del _cache[obj.name]
        return None
    return seg


def method_changed(group: bpy.types.PropertyGroup, context: bpy.types.Context) -> None:
    """Property update of the panel's Method: a new method starts from its own merge angle (HCC 90, HCC+ 45)."""
    group.merge_angle = core.settings.DEFAULT_MERGE_ANGLE[group.method]


def regranulate(group: bpy.types.PropertyGroup, context: bpy.types.Context) -> None:
    """Property update of the panel's Granularity and Minimum Length: re-cut the cached detection."""
    obj = context.active_object
    try:
        settings = core.Settings(**{name: getattr(group, name) for name in core.settings.FIELDS})
    except ValueError:
        return
    reading = {name: getattr(group, name) for name in READ_NAMES}
    seg = cached(obj, settings, reading, context.scene)
    if seg is None:
        return
    seg = seg.at(merge_angle=settings.merge_angle, min_length=settings.min_length)
    api.write_markers(context.scene, seg, group.marker_prefix, obj)
    remember(obj, seg, settings, reading, context.scene)
    show(context, obj, seg)


def show(context: bpy.types.Context, obj: bpy.types.Object, seg: core.Segmentation, actions: int = 0) -> None:
    """The panel's summary and list of primitives (window-manager state: never saved with the file)."""
    result = context.window_manager.mocapseg_result
    result.armature, result.action, result.method = obj.name, obj.animation_data.action.name, seg.method
    result.boundaries, result.components = seg.boundaries.size, seg.components
    result.variance, result.seconds, result.actions = seg.explained_variance, seg.timings["total"], actions
    result.primitives.clear()
    strengths = [-1.0, *seg.strengths.tolist()]  # the strength of each primitive's first frame (the take's: none)
    for i, ((start, end), strength) in enumerate(zip(seg.segment_frames, strengths), start=1):
        item = result.primitives.add()
        item.index, item.start, item.end, item.strength = i, start, end, strength
