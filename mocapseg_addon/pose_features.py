"""The pose bones' rotation curves, sampled per frame, as ``core`` feature rows."""

from __future__ import annotations

import re
import zlib
from collections.abc import Generator
from dataclasses import dataclass

import bpy
import numpy as np

from ..core import features as core_features
from ..core import mirror as core_mirror
from .action_io import ActionError, Keys, assigned_fcurves, key_coordinates, keys_are_samples, sample
from .steps import drain

#: the property each rotation mode keys, and how many channels it has
ROTATION_PATHS = {
    **{order: ("rotation_euler", 3) for order in core_features.EULER_ORDERS},
    "QUATERNION": ("rotation_quaternion", 4),
    "AXIS_ANGLE": ("rotation_axis_angle", 4),
}
_BONE_PATH = re.compile(r'^pose\.bones\["((?:[^"\\]|\\.)*)"\]\.(\w+)$')
#: what a bone's feature columns hold, per representation (``core.features.bone_features``)
CHANNELS = {"quaternion": ("w", "x", "y", "z"), "euler": ("x", "y", "z")}


@dataclass(frozen=True)
class Take:
    """What was read: feature rows, the frames they stand for, and where they came from (the bones read, and
    each feature column's bone and channel: what two takes must share to be compared, :func:`columns`)."""

    features: np.ndarray
    first_frame: int
    bones: tuple[str, ...]
    columns: tuple[tuple[str, str], ...]
    #: the bones read that have no parent: their rotation turns with the body's heading
    roots: tuple[str, ...] = ()

    @property
    def heading(self) -> list[int]:
        """The columns that turn with the body's heading: the root bones' rotation (not their location), which
        the kinds are read without (``core.segment(..., heading=...)``)."""
        return [i for i, (bone, channel) in enumerate(self.columns)
                if bone in self.roots and not channel.startswith("location")]  # fmt: skip

    @property
    def mirror(self) -> tuple[np.ndarray, np.ndarray] | None:
        """Each column's mirror left for right, from the bones' names (``core.segment(..., mirror=...)``): where
        a bout's repetitions alternate sides, one side is the mirror of the other."""
        return core_mirror.of_columns(self.columns)


def _unescape(name: str) -> str:
    return name.replace('\\"', '"').replace("\\\\", "\\")


def _bone_curves(fcurves) -> dict[tuple[str, str], dict[int, bpy.types.FCurve]]:
    out: dict[tuple[str, str], dict[int, bpy.types.FCurve]] = {}
    for fc in fcurves:
        m = _BONE_PATH.match(fc.data_path)
        if m:
            out.setdefault((_unescape(m.group(1)), m.group(2)), {})[fc.array_index] = fc
    return out


#: the longest take read (frames); a range beyond it is a stray key, not motion
MAX_FRAMES = 1_000_000


def rotation_range(fcurves: list[bpy.types.FCurve], action: str) -> tuple[int, int]:
    """The whole frames the rotation curves' keys span: what is segmented.

    Keys on other curves (a stray location key far away) do not stretch it;
    a span beyond :data:`MAX_FRAMES` is refused, naming the curve that reaches furthest.
    """
    if not fcurves:
        raise ActionError(f"action '{action}' has no rotation curves for the chosen bones")
    keyed = [fc for fc in fcurves if len(fc.keyframe_points)]
    if not keyed:
        raise ActionError(f"action '{action}' has no keyframes on its rotation curves")
    start, first_fc = min(((fc.keyframe_points[0].co[0], fc) for fc in keyed), key=lambda x: x[0])
    end, last_fc = max(((fc.keyframe_points[-1].co[0], fc) for fc in keyed), key=lambda x: x[0])
    first, last = round(start), round(end)
    if last - first + 1 < 3:
        raise ActionError(f"action '{action}' is too short ({last - first + 1} frames; 3 needed)")
    if last - first + 1 > MAX_FRAMES:
        far, frame = (first_fc, start) if abs(start) > abs(end) else (last_fc, end)
        raise ActionError(
            f"the rotation keys of '{action}' span {last - first + 1:,} frames (more than {MAX_FRAMES:,}): "
            f"curve {far.data_path}[{far.array_index}] has a key at frame {round(frame):,}"
        )
    return first, last


def rotation_span(obj: bpy.types.Object) -> tuple[int, int]:
    """The frames ``obj``'s bone rotation curves span (:func:`rotation_range`), or why there are none."""
    curves = rotation_curves(obj)
    if not curves:
        raise ActionError(no_rotation_curves(obj))
    return rotation_range(curves, obj.animation_data.action.name)


def rotation_curves(obj: bpy.types.Object) -> list[bpy.types.FCurve]:
    """Every bone's rotation curves, each in its bone's own rotation mode."""
    curves = _bone_curves(assigned_fcurves(obj))
    return [
        fc
        for pb in obj.pose.bones
        if pb.rotation_mode in ROTATION_PATHS
        for fc in curves.get((pb.name, ROTATION_PATHS[pb.rotation_mode][0]), {}).values()
    ]


def is_selected(pb: bpy.types.PoseBone) -> bool:
    """Bone selection: on the pose bone from Blender 5.0, on its armature bone before."""
    return pb.select if hasattr(pb, "select") else pb.bone.select


def _columns(channels: dict[int, bpy.types.FCurve], frames: np.ndarray, current, count: int) -> np.ndarray:
    """Channel curves sampled at ``frames``; a missing channel holds the bone's current value."""
    return np.column_stack(
        [sample(channels[i], frames) if i in channels else np.full(len(frames), current[i]) for i in range(count)]
    )


def read(
    obj: bpy.types.Object,
    *,
    bones: str = "ALL",
    representation: str = "quaternion",
    include_root_location: bool = False,
) -> Take:
    """Sample every animated bone rotation of ``obj``'s action at each frame its rotation curves span.

    ``bones`` is ``"ALL"`` or ``"SELECTED"`` (selected pose bones).  Each bone is
    read in its own ``rotation_mode``; a bone whose mode has no curves is not
    animated and is skipped, and a missing channel holds the bone's current
    value.  Raises :class:`ActionError` with a message for the user.
    """
    return drain(read_steps(obj, bones=bones, representation=representation,
                            include_root_location=include_root_location))  # fmt: skip


@dataclass(frozen=True)
class _Plan:
    """What :func:`read_steps` reads: the bones (each with its mode, property, channel count and curves by
    index), the frames, and the root's location curves when asked for."""

    action: bpy.types.Action
    used: list[tuple[bpy.types.PoseBone, str, str, int, dict[int, bpy.types.FCurve]]]
    frames: np.ndarray
    root: tuple[bpy.types.PoseBone, dict[int, bpy.types.FCurve]] | None


def _plan(obj: bpy.types.Object, bones: str, include_root_location: bool) -> _Plan:
    if obj is None or obj.type != "ARMATURE":
        raise ActionError(
            "select an armature: the active object is " + ("nothing" if obj is None else f"a {obj.type.lower()}")
        )
    action = obj.animation_data.action if obj.animation_data else None
    curves = _bone_curves(assigned_fcurves(obj))
    pose_bones = list(obj.pose.bones)
    if bones == "SELECTED":
        pose_bones = [pb for pb in pose_bones if is_selected(pb)]
        if not pose_bones:
            raise ActionError("no bones selected: select pose bones or read all bones")
    used = []
    for pb in pose_bones:
        mode = pb.rotation_mode
        if mode not in ROTATION_PATHS:
            raise ActionError(f"bone '{pb.name}' uses rotation mode {mode!r}, which mocapseg cannot read")
        path, count = ROTATION_PATHS[mode]
        if curves.get((pb.name, path)):
            used.append((pb, mode, path, count, curves[(pb.name, path)]))
    if not used:
        raise ActionError(no_rotation_curves(obj))
    first, last = rotation_range([fc for *_, channels in used for fc in channels.values()], action.name)
    root = None
    if include_root_location:
        pb = next((pb for pb in obj.pose.bones if pb.parent is None), None)
        if pb is not None and curves.get((pb.name, "location")):
            root = pb, curves[(pb.name, "location")]
    return _Plan(action, used, np.arange(first, last + 1), root)


def _labels(plan: _Plan, representation: str) -> tuple[tuple[str, str], ...]:
    out = [(pb.name, channel) for pb, *_ in plan.used for channel in CHANNELS[representation]]
    if plan.root is not None:
        out += [(plan.root[0].name, f"location {axis}") for axis in "xyz"]
    return tuple(out)


def columns(obj: bpy.types.Object, *, bones: str = "ALL", representation: str = "quaternion",
            include_root_location: bool = False) -> tuple[tuple[str, str], ...]:  # fmt: skip
    """Each feature column's bone and channel, as :func:`read` would give them, without sampling a curve: takes
    of one skeleton hold the same columns (in any order), and only they can share kinds (``api.group``)."""
    return _labels(_plan(obj, bones, include_root_location), representation)


def no_rotation_curves(obj: bpy.types.Object) -> str:
    """Why ``obj``'s action gives no rotation curves: none for its bones, or it plays another object's slot."""
    action = obj.animation_data.action
    slot = obj.animation_data.action_slot if hasattr(obj.animation_data, "action_slot") else None
    others = [u.name for u in slot.users() if u != obj] if slot is not None and hasattr(slot, "users") else []
    if others:
        return (f"'{obj.name}' plays slot '{slot.name_display}' of action '{action.name}', which is also "
                f"{', '.join(repr(n) for n in others)}'s and animates none of its bones' rotations: "
                "choose this armature's own slot (Action Slot in the Dope Sheet's Action editor)")  # fmt: skip
    if slot is not None:
        return f"action '{action.name}' (slot '{slot.name_display}') has no rotation curves for the chosen bones"
    return f"action '{action.name}' has no rotation curves for the chosen bones"


def read_steps(
    obj: bpy.types.Object,
    *,
    bones: str = "ALL",
    representation: str = "quaternion",
    include_root_location: bool = False,
) -> Generator[tuple[int, int], None, Take]:
    """:func:`read` one bone per step: yields ``(bones read, bones to read)``, returns the :class:`Take`."""
    plan = _plan(obj, bones, include_root_location)
    action, used, frames = plan.action, plan.used, plan.frames
    blocks, names = [], []
    for done, (pb, mode, path, count, channels) in enumerate(used):
        yield done, len(used)
        values = _columns(channels, frames, getattr(pb, path), count)
        if not np.all(np.isfinite(values)):
            raise ActionError(f"bone '{pb.name}' has NaN or infinite keys in '{action.name}'")
        try:
            blocks.append(core_features.bone_features(values, mode, representation))
        except ValueError as exc:
            raise ActionError(f"bone '{pb.name}': {exc}") from None
        names.append(pb.name)
    if plan.root is not None:
        root, channels = plan.root
        loc = _columns(channels, frames, root.location, 3)
        if not np.all(np.isfinite(loc)):
            raise ActionError(f"bone '{root.name}' has NaN or infinite location keys")
        blocks.append(core_features.root_location(loc, np.hstack(blocks)))
    roots = tuple(pb.name for pb, *_ in used if pb.parent is None)
    return Take(np.hstack(blocks), int(frames[0]), tuple(names), _labels(plan, representation), roots)


class _Checksum:
    """CRC-32 over everything fed to it: a detection going stale is no adversary, and CRC is several times
    faster than a cryptographic hash over megabytes of keys."""

    def __init__(self) -> None:
        self.value = 0

    def update(self, data: bytes) -> None:
        self.value = zlib.crc32(data, self.value)


def _digest_curve(h: _Checksum, fc: bpy.types.FCurve, frames: np.ndarray) -> None:
    """What :func:`.action_io.sample` reads of ``fc``: the key coordinates, and where it evaluates the curve
    (sparse keys, sub-frame times, modifiers) every key attribute and the modifiers' settings too."""
    co = key_coordinates(fc)
    h.update(f"{fc.data_path}[{fc.array_index}] {len(co)} {fc.extrapolation}".encode())
    h.update(co.tobytes())
    if keys_are_samples(fc, co, frames):
        return
    for value in Keys.read(fc, handles=True).values.values():
        h.update(value.tobytes())
    _digest_modifiers(h, fc)


def _digest_modifiers(h: _Checksum, fc: bpy.types.FCurve) -> None:
    """Every setting of ``fc``'s modifiers."""
    for mod in fc.modifiers:
        for prop in mod.bl_rna.properties:
            if prop.type in {"BOOLEAN", "INT", "FLOAT", "STRING", "ENUM"} and prop.identifier != "rna_type":
                value = getattr(mod, prop.identifier)
                h.update(repr(tuple(value) if getattr(prop, "is_array", False) else value).encode())


def _digest_outline(h: _Checksum, fc: bpy.types.FCurve) -> None:
    """What can change of ``fc`` without Blender's dependency graph hearing of it, read without copying its keys:
    how many keys, the first and the last, and its modifiers (adding one tags nothing)."""
    kp = fc.keyframe_points
    ends = (tuple(kp[0].co), tuple(kp[len(kp) - 1].co)) if len(kp) else ()
    h.update(f"{fc.data_path}[{fc.array_index}] {len(kp)} {fc.extrapolation} {ends}".encode())
    _digest_modifiers(h, fc)


def fingerprint(obj: bpy.types.Object, *, bones: str = "ALL", include_root_location: bool = False,
                keys: bool = True) -> int:  # fmt: skip
    """A digest of everything :func:`read_steps` would read: which bones (and so the bone selection), their
    modes, their curves' keys and the current values standing in for missing channels.

    A cached detection describes the take only while this is unchanged.  It
    copies the keys out (``foreach_get``: most of its cost, about 20 ms on a
    6,250-frame, 96-curve take), never samples a curve.  With ``keys`` False it
    reads of each curve only its outline (:func:`_digest_outline`, a
    millisecond): what the slider checks while the dependency graph reports no
    edit of the take (:mod:`.live`).
    """
    plan = _plan(obj, bones, include_root_location)
    h = _Checksum()
    h.update(f"{plan.action.session_uid} {plan.frames[0]} {plan.frames[-1]}".encode())
    parts = [(pb.name, mode, getattr(pb, path), count, channels) for pb, mode, path, count, channels in plan.used]
    if plan.root is not None:
        parts.append((plan.root[0].name, "location", plan.root[0].location, 3, plan.root[1]))
    for name, mode, current, count, channels in parts:
        h.update(f"{name}\0{mode}\0{[current[i] for i in range(count) if i not in channels]}".encode())
        for i in sorted(channels):
            if keys:
                _digest_curve(h, channels[i], plan.frames)
            else:
                _digest_outline(h, channels[i])
    return h.value
