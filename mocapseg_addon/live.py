"""The granularity slider: the last Detect of each armature, re-cut at once when the panel's *Granularity*,
*Minimum Length* or *Cut At* changes, without sampling the action or clustering again.

HCC's and HCC+'s levels hold every granularity (``core.hcc.levels``), so a new merge
angle or minimum length is ``Segmentation.at``: a comparison and a pass over
the boundaries.  A detection is re-cut only while it still describes the
take: the same armature and action (as data-blocks), the same settings
but the granularity, the same frame rate, and the same keys and bones read
(:func:`.pose_features.fingerprint`, which copies the keys out but never
samples them).  Otherwise the slider changes nothing and the panel says why
(``MocapsegResult.note``); it never raises into Blender's property update.
A Split's own detection is not Detect's, and is never re-cut into markers.

Copying every key out is most of what a move would cost (it grows with the
take), so a move copies them only when Blender's dependency graph updated the
take's action, armature or object since they were last checked (an edit in
any editor, ``FCurve.update()``, a key inserted or removed, an undo); else it
reads each curve's outline (its key count, first and last key and modifiers:
what changes without the graph hearing of it).
"""

import itertools
from dataclasses import dataclass

import bpy

from .. import core
from . import api, pose_features
from .action_io import ActionError

#: the panel's options that say how the action is read, beside the ``core.Settings`` fields
READ_NAMES = ("bones", "include_root_location", "fps")
#: the settings a cached detection is re-cut at (``Segmentation.at``)
AFTER_THE_FACT = ("merge_angle", "min_length", "level")
#: what a cached detection was made from, in the order the slider reports a change
KEY_PARTS = ("action", "settings", "reading", "frame rate", "keys or bones")



@dataclass
class _Kept:
    """A Detect kept for the slider: what it read (:func:`_key`), the detection, the outline of its curves
    (:func:`_key` without the keys) and the dependency graph's update count when its keys were last checked."""

    key: tuple
    seg: core.Segmentation
    outline: int
    checked: int


#: armature (``session_uid``: the same object across renames and undo) -> its kept Detect
_cache: dict[int, _Kept] = {}
#: the dependency graph's updates, counted; and per action, armature or object (``session_uid``) the count at
#: the last update that named it
_updates = itertools.count(1)
_touched: dict[int, int] = {}
_now = [0]


@bpy.app.handlers.persistent
def noticed(scene: bpy.types.Scene, depsgraph: bpy.types.Depsgraph) -> None:
    """``depsgraph_update_post``: note which actions, armatures and objects Blender updated."""
    _now[0] = count = next(_updates)
    for update in depsgraph.updates:
        block = update.id.original
        if isinstance(block, bpy.types.Action | bpy.types.Object | bpy.types.Armature):
            _touched[block.session_uid] = count


def _settle() -> int:
    """Have Blender evaluate what is pending (so the edits of a script are noticed too); the update count."""
    view_layer = bpy.context.view_layer
    if view_layer is not None:
        view_layer.update()
    return _now[0]


def _edited_since(obj: bpy.types.Object, count: int) -> bool:
    """Whether the dependency graph updated ``obj``, its armature or its action after update ``count``."""
    action = obj.animation_data.action if obj.animation_data else None
    blocks = (obj, obj.data, action)
    return any(_touched.get(b.session_uid, 0) > count for b in blocks if b is not None)


def register() -> None:
    bpy.app.handlers.depsgraph_update_post.append(noticed)


def unregister() -> None:
    if noticed in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.remove(noticed)


def _key(obj: bpy.types.Object, settings: core.Settings, reading: dict, scene: bpy.types.Scene,
         keys: bool = True) -> tuple:  # fmt: skip
    action = obj.animation_data.action if obj.animation_data else None
    fixed = {k: v for k, v in settings.to_dict().items() if k not in AFTER_THE_FACT}
    prints = pose_features.fingerprint(obj, bones=reading["bones"], keys=keys,
                                       include_root_location=reading["include_root_location"])  # fmt: skip
    return (
        action.session_uid if action else None,
        tuple(sorted(fixed.items())),
        tuple(sorted(reading.items())),
        api.scene_fps(scene),
        prints,
    )


def remember(obj: bpy.types.Object, seg: core.Segmentation, settings: core.Settings, reading: dict,
             scene: bpy.types.Scene) -> None:  # fmt: skip
    """Keep Detect's detection of ``obj`` for the slider, with what it was made from."""
    checked = _settle()
    outline = _key(obj, settings, reading, scene, keys=False)[-1]
    _cache[obj.session_uid] = _Kept(_key(obj, settings, reading, scene), seg, outline, checked)


def kept(obj: bpy.types.Object) -> core.Segmentation | None:
    """``obj``'s kept detection, or None."""
    entry = _cache.get(obj.session_uid)
    return entry.seg if entry else None


def replace(obj: bpy.types.Object, seg: core.Segmentation) -> None:
    """Keep ``seg`` in place of ``obj``'s detection (the same take, cut or grouped differently)."""
    _cache[obj.session_uid].seg = seg


def playing(obj: bpy.types.Object) -> core.Segmentation | None:
    """``obj``'s kept detection when it was made of the action ``obj`` plays, else None."""
    kept = _cache.get(obj.session_uid)
    action = obj.animation_data.action if obj.animation_data else None
    if kept is None or action is None or kept.key[0] != action.session_uid:
        return None
    return kept.seg


def detection_at(obj: bpy.types.Object, frames: list[int]) -> core.Segmentation | None:
    """``obj``'s kept detection when its boundaries are exactly ``frames`` and its action is the one it
    plays: what Split names its pieces' kinds after and makes its loops cyclic from; else None."""
    seg = playing(obj)
    return seg if seg is not None and seg.boundary_frames.tolist() == sorted(int(f) for f in frames) else None


def forget() -> None:
    """Drop every kept detection: after Clear the slider has no markers to re-cut until the next Detect."""
    _cache.clear()


def recut(obj: bpy.types.Object | None, group: bpy.types.PropertyGroup, scene: bpy.types.Scene) -> core.Segmentation:
    """``obj``'s Detect at the panel's granularity, its markers rewritten; :class:`ActionError` saying why not."""
    if obj is None or obj.type != "ARMATURE":
        raise ActionError("Granularity re-cuts the active armature's last Detect: make an armature active")
    if obj.session_uid not in _cache:
        raise ActionError(f"'{obj.name}' has no Detect to re-cut (a Split's own detection is not kept): run Detect")
    try:
        settings = core.Settings(**{name: getattr(group, name) for name in core.settings.FIELDS})
    except ValueError as exc:
        raise ActionError(str(exc)) from None
    reading = {name: getattr(group, name) for name in READ_NAMES}
    entry = _cache[obj.session_uid]
    count = _settle()
    now = _key(obj, settings, reading, scene, keys=False)
    changed = [part for part, a, b in zip(KEY_PARTS[:-1], entry.key, now) if a != b]
    if not changed and now[-1] != entry.outline:
        changed = [KEY_PARTS[-1]]
    elif not changed and _edited_since(obj, entry.checked):  # the graph heard of an edit: compare every key
        if _key(obj, settings, reading, scene)[-1] != entry.key[-1]:
            changed = [KEY_PARTS[-1]]
        else:
            entry.checked = count
    if changed:
        raise ActionError(f"the {' and '.join(changed)} of '{obj.name}' changed since its Detect: run Detect again")
    entry.seg = seg = entry.seg.at(**{name: getattr(settings, name) for name in AFTER_THE_FACT})
    api.write_markers(scene, seg, group.marker_prefix, obj)
    return seg


def method_changed(group: bpy.types.PropertyGroup, context: bpy.types.Context) -> None:
    """Property update of the panel's Method: a new method starts from its own merge angle (HCC 90, HCC+ 30)."""
    group.merge_angle = core.settings.DEFAULT_MERGE_ANGLE[group.method]


def regranulate(group: bpy.types.PropertyGroup, context: bpy.types.Context) -> None:
    """Property update of the panel's Granularity, Minimum Length and Cut At: re-cut the cached detection, or say
    in the panel why not.  Nothing escapes into Blender (which would print a traceback and tell the user nothing)."""
    obj = context.active_object
    note = ""
    try:
        seg = recut(obj, group, context.scene)
    except ActionError as exc:
        note = f"Granularity changed nothing: {exc}"
    except Exception as exc:  # a bug: reported in the panel all the same, the markers as they were
        note = f"Granularity failed ({exc.__class__.__name__}: {exc}); the markers are as they were"
    else:
        show(context, obj, seg)
        if seg.grouped is not None and not seg.kinds_shared:
            note = ("Kinds are this take's own at this granularity, not those Group Takes shared across takes: "
                    "move back, or run Group Takes again")  # fmt: skip
    context.window_manager.mocapseg_result.note = note


def show(context: bpy.types.Context, obj: bpy.types.Object, seg: core.Segmentation, actions: int = 0) -> None:
    """The panel's summary and list of primitives (window-manager state: never saved with the file)."""
    result = context.window_manager.mocapseg_result
    result.armature_uid, result.note = obj.session_uid, ""
    result.armature, result.action, result.method = obj.name, obj.animation_data.action.name, seg.method
    result.level = seg.level
    result.repetitions = seg.repetition_count
    result.loops = seg.loop_count if seg.level == "repetition" else 0
    result.boundaries, result.components = seg.boundaries.size, seg.components
    result.variance, result.seconds, result.actions = seg.explained_variance, seg.timings["total"], actions
    result.primitives.clear()
    strengths = [-1.0, *seg.strengths.tolist()]  # the strength of each primitive's first frame (the take's: none)
    rows = zip(seg.segment_frames, strengths, seg.kinds.tolist(), seg.repetitions.tolist(), seg.loops.tolist())
    for i, ((start, end), strength, kind, repetition, loop) in enumerate(rows, start=1):
        item = result.primitives.add()
        item.index, item.start, item.end, item.strength = i, start, end, strength
        item.kind, item.repetition, item.loop = kind, repetition, loop
