"""Reading and writing action F-curves across Blender 4.2 - 5.x.

4.2/4.3 keep F-curves on ``Action.fcurves``.  4.4 introduced slotted actions:
F-curves live in ``action.layers[].strips[].channelbag(slot)``, and 5.0
removed ``Action.fcurves``.  Everything else in the add-on goes through the
helpers here, so that difference lives in one file.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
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


def key_coordinates(fcurve: bpy.types.FCurve) -> np.ndarray:
    """Every key's (frame, value) as float32 (keys x 2): Blender's own type, which ``foreach_get`` copies
    in one go (any other is converted value by value, about 7x slower); widening afterwards is exact."""
    co = np.empty(2 * len(fcurve.keyframe_points), dtype=np.float32)
    fcurve.keyframe_points.foreach_get("co", co)
    return co.reshape(-1, 2)


def keys_are_samples(fcurve: bpy.types.FCurve, co: np.ndarray, frames: np.ndarray) -> bool:
    """Whether the keys ``co`` are ``fcurve``'s values at ``frames`` as they stand: one key on each frame, no
    modifier.  :func:`sample` reads such a curve's keys, and evaluates any other."""
    return len(co) == len(frames) > 0 and not fcurve.modifiers and np.array_equal(co[:, 0], frames)


def sample(fcurve: bpy.types.FCurve, frames: np.ndarray) -> np.ndarray:
    """``fcurve`` evaluated at every frame in ``frames`` (consecutive integers).

    Mocap curves usually hold one key per frame: then the key values are the
    samples and ``foreach_get`` reads them all at once, an order of magnitude
    faster than ``evaluate`` per frame.  Sparse keys, sub-frame key times and
    F-curve modifiers take the exact path.
    """
    if len(fcurve.keyframe_points) == len(frames) and not fcurve.modifiers:  # the keys may be the samples
        co = key_coordinates(fcurve)
        if keys_are_samples(fcurve, co, frames):
            return co[:, 1].astype(np.float64)
    evaluate = fcurve.evaluate
    return np.fromiter((evaluate(f) for f in frames.tolist()), dtype=np.float64, count=len(frames))


def all_fcurves(action: bpy.types.Action) -> list[bpy.types.FCurve]:
    """Every F-curve of ``action``, of every slot, in a fixed order (a copy of it lists its curves alike)."""
    if not SLOTTED:
        return list(action.fcurves)
    return [fc for layer in action.layers for strip in layer.strips for bag in strip.channelbags for fc in bag.fcurves]


#: per-key attributes, with how many values each holds; read and written whole, so a trimmed copy keeps them
KEY_ATTRIBUTES = {
    "co": 2, "handle_left": 2, "handle_right": 2, "interpolation": 1, "handle_left_type": 1,
    "handle_right_type": 1, "easing": 1, "amplitude": 1, "back": 1, "period": 1, "type": 1,
}  # fmt: skip
FLOAT_ATTRIBUTES = {"co", "handle_left", "handle_right", "amplitude", "back", "period"}
HANDLES = ("handle_left", "handle_right")
#: handle types whose handles Blender sets itself whenever a curve changes (AUTO, VECTOR, AUTO_CLAMPED)
DERIVED_HANDLES = (1, 2, AUTO_CLAMPED)


def _buffer(attr: str, n: int) -> np.ndarray:
    """A buffer in the type Blender stores ``attr`` in (float32, or one byte for the enums):
    ``foreach_get``/``foreach_set`` copy those in one go, and convert any other value by value."""
    return np.empty(n * KEY_ATTRIBUTES[attr], dtype=np.float32 if attr in FLOAT_ATTRIBUTES else np.uint8)


@dataclass
class Keys:
    """Every attribute of every key of one F-curve that the curve's shape depends on, as arrays.

    Handles are left out when nothing uses them: no key is Bezier and
    every handle type is one Blender recalculates from the keys before a
    handle is ever used (after a change of interpolation, say).  On mocap
    curves (linear keys, auto-clamped handles) that halves what a split
    reads.
    """

    values: dict[str, np.ndarray]

    @classmethod
    def read(cls, fcurve: bpy.types.FCurve, *, handles: bool | None = None) -> Keys:
        """``handles``: read them (True), not (False), or when the curve's shape uses them (None)."""
        points = fcurve.keyframe_points
        n = len(points)

        def get(attr: str) -> np.ndarray:
            out = _buffer(attr, n)
            points.foreach_get(attr, out)
            return out.reshape(n, KEY_ATTRIBUTES[attr]) if KEY_ATTRIBUTES[attr] > 1 else out

        values = {attr: get(attr) for attr in KEY_ATTRIBUTES if attr not in HANDLES}
        if handles is None:
            handles = bool(
                np.any(values["interpolation"] == BEZIER)
                or not np.isin(values["handle_left_type"], DERIVED_HANDLES).all()
                or not np.isin(values["handle_right_type"], DERIVED_HANDLES).all()
            )
        if handles:
            values.update({attr: get(attr) for attr in HANDLES})
        return cls(values)

    def __len__(self) -> int:
        return len(self.values["co"])

    def as_added(self, fresh: dict[str, np.ndarray]) -> frozenset[str]:
        """The attributes (but ``co``) every key holds at ``fresh``'s value, what a freshly added key has,
        and those not read."""
        unread = frozenset(KEY_ATTRIBUTES) - self.values.keys()
        return unread | {a for a, v in self.values.items() if a != "co" and np.all(v == fresh[a][0])}

    @functools.cached_property
    def times(self) -> np.ndarray:
        """The key times, contiguous (a strided column would be copied by every search)."""
        return np.ascontiguousarray(self.values["co"][:, 0])

    def spans(self, edges: Sequence[int]) -> list[tuple[int, int, bool]]:
        """For each piece between consecutive ``edges``: the slice of keys inside it, and whether keys sit
        on both its ends; all pieces in two searches (searched as float32, the keys' own type)."""
        at = np.asarray(edges, dtype=np.float32)
        lo, hi = self.times.searchsorted(at, "left"), self.times.searchsorted(at, "right")
        on = np.zeros(len(at), dtype=bool)
        inside = lo < len(self.times)
        on[inside] = self.times[lo[inside]] == at[inside]
        return [(int(lo[i]), int(hi[i + 1]), bool(on[i] and on[i + 1])) for i in range(len(at) - 1)]


def cut_values(fcurve: bpy.types.FCurve, frames: list[int]) -> list[float]:
    """The curve's own value (its keys, without modifiers) at each of ``frames``."""
    modifiers = [(m, m.mute) for m in fcurve.modifiers]
    for m, _ in modifiers:
        m.mute = True
    try:
        return [fcurve.evaluate(f) for f in frames]
    finally:
        for m, mute in modifiers:
            m.mute = mute


FREE = 0  # Keyframe.handle_*_type


def _bezier_split(p0, p1, p2, p3, frame: float):
    """Where the Bezier segment p0..p3 (Blender's handle correction applied) crosses ``frame``, split there.

    Returns the new key's point and handles and the two outer handles as they
    become: (point, left, right, p0_right, p3_left), so both halves trace
    exactly the segment they came from.
    """
    p0, p1, p2, p3 = (np.asarray(p, dtype=np.float64) for p in (p0, p1, p2, p3))
    reach = (p1[0] - p0[0]) + (p3[0] - p2[0])
    if reach > p3[0] - p0[0] > 0:  # as Blender's evaluation does, shorten handles that overshoot in time
        scale = (p3[0] - p0[0]) / reach
        p1, p2 = p0 + (p1 - p0) * scale, p3 + (p2 - p3) * scale

    def x(t: float) -> float:
        u = 1 - t
        return u**3 * p0[0] + 3 * u * u * t * p1[0] + 3 * u * t * t * p2[0] + t**3 * p3[0]

    lo, hi = 0.0, 1.0
    for _ in range(60):  # x(t) rises through the segment
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if x(mid) < frame else (lo, mid)
    t = (lo + hi) / 2
    a, b, c = p0 + (p1 - p0) * t, p1 + (p2 - p1) * t, p2 + (p3 - p2) * t
    d, e = a + (b - a) * t, b + (c - b) * t
    return d + (e - d) * t, d, e, a, c


def _with_cut(keys: dict, frame: int, value: float) -> dict:
    """``keys`` (arrays of one curve, in time order) with a key at ``frame``, unless one is there.

    Inside a Bezier segment the segment is split where it crosses the frame
    (its two outer handles shortened accordingly, made free), so the curve
    keeps its exact shape; elsewhere (linear, constant, beyond the keys) the
    key takes the curve's value there.
    """
    times = keys["co"][:, 0]
    after = int(np.searchsorted(times, frame, "left"))
    n = len(times)
    if after < n and times[after] == frame:
        return keys
    before = after - 1
    like = before if before >= 0 else after
    new = {attr: v[like].copy() for attr, v in keys.items()}
    point = np.array([frame, value], dtype=np.float32)
    new["co"] = point
    if "handle_left" in keys:  # handles that matter: the new key's own, free; else Blender's to set, as beside it
        new["handle_left"], new["handle_right"] = point.copy(), point.copy()
        new["handle_left_type"] = new["handle_right_type"] = FREE
    if 0 <= before and after < n and keys["interpolation"][before] == BEZIER:
        co, left, right = keys["co"], keys["handle_left"], keys["handle_right"]
        at, new_left, new_right, outer_right, outer_left = _bezier_split(co[before], right[before], left[after],
                                                                         co[after], frame)  # fmt: skip
        new["co"] = np.array([frame, at[1]], dtype=np.float32)
        new["handle_left"], new["handle_right"] = new_left.astype(np.float32), new_right.astype(np.float32)
        new["interpolation"] = BEZIER
        right[before], keys["handle_right_type"][before] = outer_right, FREE
        left[after], keys["handle_left_type"][after] = outer_left, FREE
    return {attr: np.insert(v, after, new[attr], axis=0) for attr, v in keys.items()}


def fresh_key(fcurve: bpy.types.FCurve) -> dict[str, np.ndarray]:
    """What a key added with ``keyframe_points.add`` holds, attribute by attribute (``fcurve`` must be empty).

    Read from Blender rather than written down: the defaults follow the
    user's preferences and the version.
    """
    points = fcurve.keyframe_points
    points.add(1)
    try:
        return Keys.read(fcurve, handles=True).values
    finally:
        points.clear()


def write_range(fcurve: bpy.types.FCurve, keys: Keys, span: tuple[int, int, bool], first: int, last: int,
                shift: float, ends: tuple[float, float], as_added: frozenset[str] = frozenset()) -> None:  # fmt: skip
    """Replace ``fcurve``'s keys with ``keys`` inside ``[first, last]`` (``span``, that piece's entry of
    :meth:`Keys.spans`), moved by ``shift`` frames.

    Every attribute of the kept keys that was read is written as it was
    (handles only where the curve uses them, :class:`Keys`), and no handle is
    recalculated, so the piece plays exactly as the source over its frames.
    Where no key sits on ``first`` or ``last`` one is added there
    (:func:`_with_cut`; ``ends`` are the curve's values at the two frames).
    The attributes in ``as_added``, which every key of the curve holds at the
    value ``keyframe_points.add`` gives (:meth:`Keys.as_added`), are left as added: on
    long takes the writes, not the keys, are what a split costs.
    """
    whole = keys.values
    lo, hi, on_both = span
    if on_both:  # keys on both cuts: the keys as they are
        unwritten = as_added - (whole.keys() & set(HANDLES) if shift else set())  # moved handles read are written
        part = {attr: v[lo:hi] for attr, v in whole.items() if attr not in unwritten}
    else:
        around = slice(max(lo - 1, 0), min(hi + 1, len(keys)))  # the keys inside and one beyond each end
        part = {attr: v[around].copy() for attr, v in whole.items()}
        part = _with_cut(_with_cut(part, first, ends[0]), last, ends[1])
        inside = (part["co"][:, 0] >= first) & (part["co"][:, 0] <= last)
        part = {attr: v[inside] for attr, v in part.items()}
    if shift:
        offset = np.array([shift, 0], dtype=np.float32)
        for attr in ("co", *HANDLES):
            if attr in part:
                part[attr] = part[attr] + offset
    points = fcurve.keyframe_points
    if len(points):
        points.clear()
    points.add(len(part["co"]))
    for attr, v in part.items():
        points.foreach_set(attr, v.ravel())


def in_place(fcurve: bpy.types.FCurve) -> None:
    """``fcurve`` with its travel from its first key to its last taken out, along a straight ramp over its
    frames, so its last key comes back to its first: a root's location curve of a loop then repeats on the
    spot, as game locomotion cycles are made.  Handles move with the keys beside them."""
    points = fcurve.keyframe_points
    n = len(points)
    if n < 2:
        return
    co = np.empty(2 * n, dtype=np.float32)
    points.foreach_get("co", co)
    co = co.reshape(n, 2)
    f0, f1 = float(co[0, 0]), float(co[-1, 0])
    if f1 <= f0:
        return
    travel = float(co[-1, 1] - co[0, 1])

    def ramp(x: np.ndarray) -> np.ndarray:
        return (travel * np.clip((x - f0) / (f1 - f0), 0.0, 1.0)).astype(np.float32)

    for attr in ("co", *HANDLES):
        v = np.empty(2 * n, dtype=np.float32)
        points.foreach_get(attr, v)
        v = v.reshape(n, 2)
        v[:, 1] -= ramp(v[:, 0])
        points.foreach_set(attr, v.ravel())
    fcurve.update()
