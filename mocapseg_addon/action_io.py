"""Reading and writing action F-curves across Blender 4.2 - 5.x.

4.2/4.3 keep F-curves on ``Action.fcurves``.  4.4 introduced slotted actions:
F-curves live in ``action.layers[].strips[].channelbag(slot)``, and 5.0
removed ``Action.fcurves``.  Everything else in the add-on goes through the
helpers here, so that difference lives in one file.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import bpy
import numpy as np

SLOTTED = bpy.app.version >= (4, 4, 0)
try:  # Blender 4.5+
    from bpy_extras.anim_utils import action_get_channelbag_for_slot as channelbag_for_slot
except ImportError:
    channelbag_for_slot = None

# enum values as ``foreach_get`` reports them
BEZIER = 2  # Keyframe.interpolation
AUTO_CLAMPED = 4  # Keyframe.handle_*_type (FREE 0, AUTO 1, VECTOR 2, ALIGNED 3)


class ActionError(ValueError):
    """A problem with the user's action, worded for the user."""


def assigned_fcurves(obj: bpy.types.Object) -> Sequence[bpy.types.FCurve]:
    """The F-curves that animate ``obj``: those of its action's assigned slot."""
    ad = obj.animation_data
    action = ad.action if ad else None
    if action is None:
        raise ActionError(f"'{obj.name}' has no action assigned")
    if not SLOTTED:
        return action.fcurves
    slot = ad.action_slot
    if slot is None:
        raise ActionError(f"'{obj.name}' uses action '{action.name}' but no action slot is assigned")
    if channelbag_for_slot is not None:
        bag = channelbag_for_slot(action, slot)
        return bag.fcurves if bag is not None else ()
    for layer in action.layers:  # 4.4 has slots but not yet the helper
        for strip in layer.strips:
            bag = strip.channelbag(slot)
            if bag is not None:
                return bag.fcurves
    return ()


def new_action(name: str, obj: bpy.types.Object) -> tuple[bpy.types.Action, object, object]:
    """A new action with a fake user, a slot for ``obj`` and a place for F-curves.

    Returns ``(action, slot, channels)``: ``channels`` has ``fcurves`` and
    ``groups`` (the action itself before 4.4, where ``slot`` is None).
    """
    action = bpy.data.actions.new(name)
    action.use_fake_user = True
    if not SLOTTED:
        return action, None, action
    slot = action.slots.new(id_type="OBJECT", name=obj.name)
    strip = action.layers.new("Layer").strips.new(type="KEYFRAME")
    return action, slot, strip.channelbags.new(slot)


def assign(obj: bpy.types.Object, action: bpy.types.Action, slot: object) -> None:
    """Assign ``action`` to ``obj``, with its slot where slots exist."""
    if obj.animation_data is None:
        obj.animation_data_create()
    obj.animation_data.action = action
    if SLOTTED and slot is not None:
        obj.animation_data.action_slot = slot


def frame_range(action: bpy.types.Action) -> tuple[int, int]:
    """The action's frame range as whole frames (first, last), both included."""
    start, end = action.frame_range
    return round(start), round(end)


def sample(fcurve: bpy.types.FCurve, frames: np.ndarray) -> np.ndarray:
    """``fcurve`` evaluated at every frame in ``frames`` (consecutive integers).

    Mocap curves usually hold one key per frame: then the key values are the
    samples and ``foreach_get`` reads them all at once, an order of magnitude
    faster than ``evaluate`` per frame.  Sparse keys, sub-frame key times and
    F-curve modifiers take the exact path.
    """
    keys = fcurve.keyframe_points
    if len(keys) == len(frames) and not fcurve.modifiers and len(frames):
        # Blender stores key coordinates as float32: a float32 buffer is copied in one go, any other
        # is converted value by value (about 7x slower); widening afterwards is exact
        co = np.empty(2 * len(keys), dtype=np.float32)
        keys.foreach_get("co", co)
        co = co.reshape(-1, 2).astype(np.float64)
        if np.array_equal(co[:, 0], frames):
            return co[:, 1].copy()
    evaluate = fcurve.evaluate
    return np.fromiter((evaluate(f) for f in frames.tolist()), dtype=np.float64, count=len(frames))


@dataclass
class KeyBlock:
    """All keyframes of one F-curve as arrays, for fast slicing into new curves."""

    data_path: str
    index: int
    group: str
    co: np.ndarray  # keys x 2
    left: np.ndarray  # keys x 2, handle_left
    right: np.ndarray  # keys x 2, handle_right
    interpolation: np.ndarray
    handle_left_type: np.ndarray
    handle_right_type: np.ndarray
    extrapolation: str
    source: bpy.types.FCurve

    @classmethod
    def read(cls, fcurve: bpy.types.FCurve) -> KeyBlock:
        keys = fcurve.keyframe_points
        n = len(keys)

        def floats(attr: str) -> np.ndarray:
            out = np.empty(2 * n)
            keys.foreach_get(attr, out)
            return out.reshape(-1, 2)

        def ints(attr: str) -> np.ndarray:
            out = np.empty(n, dtype=np.int32)
            keys.foreach_get(attr, out)
            return out

        return cls(
            fcurve.data_path,
            fcurve.array_index,
            fcurve.group.name if fcurve.group else "",
            floats("co"),
            floats("handle_left"),
            floats("handle_right"),
            ints("interpolation"),
            ints("handle_left_type"),
            ints("handle_right_type"),
            fcurve.extrapolation,
            fcurve,
        )


def write_keys(channels: object, block: KeyBlock, first: int, last: int, shift: float) -> None:
    """Copy ``block``'s keys inside ``[first, last]`` into a new F-curve of ``channels``, shifted by ``shift``.

    Where the source has no key exactly at ``first`` or ``last``, a key with the
    source's evaluated value is added there, so the piece starts and ends on
    the source's pose.
    """
    times = block.co[:, 0]  # sorted, as Blender keeps them
    lo, hi = np.searchsorted(times, first, "left"), np.searchsorted(times, last, "right")
    co, left, right = block.co[lo:hi], block.left[lo:hi], block.right[lo:hi]
    interp = block.interpolation[lo:hi]
    lt, rt = block.handle_left_type[lo:hi], block.handle_right_type[lo:hi]
    starts_on_key = len(co) and co[0, 0] == first
    ends_on_key = len(co) and co[-1, 0] == last

    def with_key(position: int, frame: int) -> None:
        nonlocal co, left, right, interp, lt, rt
        point = np.array([[frame, block.source.evaluate(frame)]])
        co, left, right = (np.insert(a, position, point, axis=0) for a in (co, left, right))
        interp = np.insert(interp, position, interp[0] if len(interp) else BEZIER)
        lt, rt = np.insert(lt, position, AUTO_CLAMPED), np.insert(rt, position, AUTO_CLAMPED)

    if not starts_on_key:
        with_key(0, first)
    if not ends_on_key:
        with_key(len(co), last)
    offset = np.array([shift, 0.0])
    fc = channels.fcurves.new(block.data_path, index=block.index)
    if block.group:
        group = channels.groups.get(block.group) or channels.groups.new(block.group)
        fc.group = group
    points = fc.keyframe_points
    points.add(len(co))
    points.foreach_set("co", (co + offset).ravel())
    points.foreach_set("handle_left", (left + offset).ravel())
    points.foreach_set("handle_right", (right + offset).ravel())
    points.foreach_set("interpolation", interp)
    points.foreach_set("handle_left_type", lt)
    points.foreach_set("handle_right_type", rt)
    if fc.extrapolation != block.extrapolation:
        fc.extrapolation = block.extrapolation
    fc.update()


def key_blocks(fcurves: Iterable[bpy.types.FCurve]) -> list[KeyBlock]:
    """Every F-curve with keys, read once."""
    return [KeyBlock.read(fc) for fc in fcurves if len(fc.keyframe_points)]
