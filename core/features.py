"""Joint rotations -> continuous feature rows (step 1 of the paper).

The paper segments on joint rotations, one row per frame.  Raw Euler angles
are not continuous: CMU files wrap at +-180 degrees, and near gimbal lock
some channels jump to another triple that per-channel unwrapping cannot
undo.  Unit quaternions with sign continuity are continuous through both, so
``"quaternion"`` is the default representation; ``"euler"`` keeps the
paper's raw angles (unwrapped per channel) for comparison.

Some recordings also turn a bone by half a turn in one frame, and back a few
frames later (CMU 131_01's right thumb, four times): the rotation itself
jumps, and read as motion each flip is the take's largest movement, so the
principal components follow a thumb.  The quaternion features undo every
step larger than :data:`FLIP_DEGREES` (:func:`without_flips`).

Rotation modes use Blender's names: ``"XYZ"`` means X is applied first, then
Y, then Z (extrinsic axes), which is scipy's lowercase ``"xyz"``.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from scipy.spatial.transform import Rotation

EULER_ORDERS = ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX")
ROTATION_MODES = (*EULER_ORDERS, "QUATERNION", "AXIS_ANGLE")
REPRESENTATIONS = ("quaternion", "euler")

#: values per frame each rotation mode stores (Blender's layout)
CHANNELS = {**dict.fromkeys(EULER_ORDERS, 3), "QUATERNION": 4, "AXIS_ANGLE": 4}


def continuous_quaternions(q: np.ndarray) -> np.ndarray:
    """Normalise (w, x, y, z) rows, flip ``q_t`` whenever ``q_t . q_{t-1} < 0``, and flip the whole track
    when its mean has ``w < 0``.

    ``q`` and ``-q`` are the same rotation; choosing the sign nearest the
    previous frame removes the jumps the double cover would otherwise add.
    That leaves the track's sign to its first frame, which the source chose
    (a keyed quaternion, an Euler angle either side of 180 degrees, a
    matrix's largest component): two takes holding the same poses could get
    features of opposite sign, and their primitives would not be compared
    alike across takes (:func:`core.group`).  So the track takes the sign
    whose mean has ``w >= 0``, the nearer of the two to no turn at all.
    """
    q = np.asarray(q, dtype=np.float64)
    norms = np.linalg.norm(q, axis=1, keepdims=True)
    if np.any(norms < 1e-12):
        raise ValueError("quaternion rotation with zero length")
    q = q / norms
    flips = np.einsum("ij,ij->i", q[1:], q[:-1]) < 0
    sign = np.where(np.concatenate(([0], np.cumsum(flips) % 2)) == 1, -1.0, 1.0)
    if float(sign @ q[:, 0]) < 0:
        sign = -sign
    return q * sign[:, None]


#: a bone turning further than this in one frame is a glitch of the recording, not motion: a pitcher's shoulder,
#: about the fastest human joint (some 7,000 degrees a second), turns 117 degrees a frame at 60 fps
FLIP_DEGREES = 150.0


def without_flips(q: np.ndarray, limit_degrees: float = FLIP_DEGREES) -> np.ndarray:
    """Sign-continuous (w, x, y, z) rows with every step of more than ``limit_degrees`` undone.

    From such a step on, the bone is turned back (in its parent's frame) so that it continues the step
    before it; when it flips back, the turn cancels.  Rows without such a step are returned as they are."""
    turned = np.abs(np.einsum("ij,ij->i", q[1:], q[:-1])) < np.cos(np.radians(limit_degrees) / 2)
    glitches = np.flatnonzero(turned)
    if len(glitches) == 0:
        return q
    rows = Rotation.from_quat(q[:, [1, 2, 3, 0]])
    out = rows.as_quat()
    ends = [*glitches[1:].tolist(), len(q) - 1]
    for t, end in zip(glitches.tolist(), ends, strict=True):
        now = Rotation.from_quat(out[t])
        step = now * Rotation.from_quat(out[t - 1]).inv() if t > 0 else Rotation.identity()
        back = step * now * rows[t + 1].inv()
        out[t + 1 : end + 1] = (back * rows[t + 1 : end + 1]).as_quat()
    return continuous_quaternions(out[:, [3, 0, 1, 2]])


def _check_mode(mode: str, values: np.ndarray) -> None:
    if mode not in CHANNELS:
        raise ValueError(f"unsupported rotation mode {mode!r}; expected one of {', '.join(ROTATION_MODES)}")
    if values.ndim != 2 or values.shape[1] != CHANNELS[mode]:
        raise ValueError(f"rotation mode {mode} needs {CHANNELS[mode]} values per frame, got shape {values.shape}")


def to_rotation(values: np.ndarray, mode: str) -> Rotation:
    """Frames of one bone's rotation channels, in Blender's layout, as a scipy ``Rotation``."""
    values = np.asarray(values, dtype=np.float64)
    _check_mode(mode, values)
    if mode in EULER_ORDERS:
        # Blender stores (x, y, z) whatever the order; scipy wants them in sequence order
        return Rotation.from_euler(mode.lower(), values[:, ["XYZ".index(axis) for axis in mode]])
    if mode == "QUATERNION":
        return Rotation.from_quat(values[:, [1, 2, 3, 0]])
    angle, axis = values[:, :1], values[:, 1:]
    norms = np.linalg.norm(axis, axis=1, keepdims=True)
    unit = np.divide(axis, norms, out=np.zeros_like(axis), where=norms > 1e-12)
    return Rotation.from_rotvec(unit * angle)


def _multiply(p: tuple[np.ndarray, ...], q: tuple[np.ndarray, ...]) -> tuple[np.ndarray, ...]:
    """Hamilton products of quaternions given as their (w, x, y, z) component arrays."""
    pw, px, py, pz = p
    qw, qx, qy, qz = q
    return (
        pw * qw - px * qx - py * qy - pz * qz,
        pw * qx + px * qw + py * qz - pz * qy,
        pw * qy - px * qz + py * qw + pz * qx,
        pw * qz + px * qy - py * qx + pz * qw,
    )


def _euler_quaternions(angles: np.ndarray, order: str) -> np.ndarray:
    """(w, x, y, z) rows of Euler angles (columns x, y, z): the first axis of ``order`` is applied first.

    Composed from the three axis rotations directly, component by component:
    an order of magnitude faster than building a scipy ``Rotation`` for long takes.
    """
    q = None
    for axis in order:
        half = angles[:, "XYZ".index(axis)] / 2
        zero = np.zeros_like(half)
        step = [np.cos(half), zero, zero, zero]
        step[1 + "XYZ".index(axis)] = np.sin(half)
        q = tuple(step) if q is None else _multiply(tuple(step), q)
    return np.column_stack(q)


def bone_features(values: np.ndarray, mode: str, representation: str = "quaternion") -> np.ndarray:
    """One bone's rotation channels -> continuous feature columns.

    ``"quaternion"``: four columns (w, x, y, z) with sign continuity, without flips (:func:`without_flips`).
    ``"euler"``: the three Euler angles, unwrapped per channel; Euler input
    keeps its own angles, other modes are converted to XYZ Euler first.
    """
    values = np.asarray(values, dtype=np.float64)
    _check_mode(mode, values)
    if representation == "quaternion":
        if mode == "QUATERNION":
            wxyz = values
        elif mode in EULER_ORDERS:
            wxyz = _euler_quaternions(values, mode)
        else:
            wxyz = to_rotation(values, mode).as_quat()[:, [3, 0, 1, 2]]
        return without_flips(continuous_quaternions(wxyz))
    if representation == "euler":
        angles = values if mode in EULER_ORDERS else to_rotation(values, mode).as_euler("xyz")
        return np.unwrap(angles, axis=0)
    raise ValueError(f"unknown representation {representation!r}; expected one of {', '.join(REPRESENTATIONS)}")


def euler_to_quaternion(angles: np.ndarray, order: str) -> np.ndarray:
    """Euler angles (frames x 3, radians, Blender order name) -> sign-continuous (w, x, y, z): the same
    rotations, flips and all."""
    if order not in EULER_ORDERS:
        raise ValueError(f"unknown Euler order {order!r}; expected one of {', '.join(EULER_ORDERS)}")
    angles = np.asarray(angles, dtype=np.float64)
    _check_mode(order, angles)
    return continuous_quaternions(_euler_quaternions(angles, order))


def stack(bones: Iterable[tuple[np.ndarray, str]], representation: str = "quaternion") -> np.ndarray:
    """Concatenate the features of ``(values, mode)`` pairs into one (frames x dims) matrix."""
    columns = [bone_features(values, mode, representation) for values, mode in bones]
    if not columns:
        raise ValueError("no rotations to build features from")
    return np.hstack(columns)


def root_location(location: np.ndarray, rotations: np.ndarray) -> np.ndarray:
    """The root's location (frames x 3) as feature columns beside ``rotations``: scaled so that its variance is
    what as many of the take's moving rotation columns hold on average.  The travel then counts as much as one
    bone's turning, whatever its units; as it stands, a walk's travel would be nearly all the take's variance,
    its first principal component a straight line, and its cuts none (CMU 12_01: 0 boundaries against 13)."""
    location = np.asarray(location, dtype=np.float64)
    spread = float(location.var(axis=0).sum())
    moving = np.asarray(rotations, dtype=np.float64).var(axis=0)
    moving = moving[moving > 0]
    if spread == 0 or moving.size == 0:
        return location - location[:1]  # no travel, or nothing to weigh it against: it adds nothing
    return (location - location.mean(axis=0)) * np.sqrt(location.shape[1] * moving.mean() / spread)


def jump_count(features: np.ndarray, threshold: float) -> int:
    """How many frame-to-frame steps move any column by more than ``threshold``.

    Used to compare representations: a real take at 120 fps has no honest
    jump of a quarter turn, so such steps are discontinuities of the encoding.
    """
    steps = np.abs(np.diff(np.asarray(features, dtype=np.float64), axis=0))
    return int(np.count_nonzero(steps.max(axis=1) > threshold))
