"""Features, filter, PCA, distance and evaluation, each against what the paper and the issue fix."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal
from scipy.spatial.transform import Rotation

from mocapseg import core
from mocapseg.core import cosine, features, lowpass, pca
from mocapseg.dev import bvh, evaluate
from testdata import BVH_FILES, DATA


@pytest.mark.parametrize("order", features.EULER_ORDERS)
def test_euler_to_quaternion_matches_composed_axis_rotations(order: str) -> None:
    rng = np.random.default_rng(0)
    angles = rng.uniform(-np.pi, np.pi, size=(50, 3))  # columns X, Y, Z as Blender stores them
    q = features.euler_to_quaternion(angles, order)
    for row, quat in zip(angles, q):
        # Blender order "XYZ": X applied first, so the matrix is Rz @ Ry @ Rx
        m = np.eye(3)
        for axis in order:
            m = Rotation.from_euler(axis.lower(), row["XYZ".index(axis)]).as_matrix() @ m
        got = Rotation.from_quat(quat[[1, 2, 3, 0]]).as_matrix()
        np.testing.assert_allclose(got, m, atol=1e-12)


def test_quaternions_are_sign_continuous() -> None:
    rng = np.random.default_rng(2)
    q = features.continuous_quaternions(rng.normal(size=(200, 4)) * rng.choice([-1, 1], size=(200, 1)))
    assert np.all(np.einsum("ij,ij->i", q[1:], q[:-1]) >= 0)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0)


def test_real_euler_wraps_vanish_in_quaternions() -> None:
    """131_01's RThumb wraps through +-180 degrees; the same rotations as quaternions move smoothly there."""
    take = bvh.read(DATA / "131_01.bvh")
    joint = next(j for j in take.joints if j.name == "RThumb")
    angles = take.rotations(joint)
    steps = np.abs(np.diff(angles, axis=0)).max(axis=1)
    wraps = np.flatnonzero(steps > np.radians(300))
    assert len(wraps) >= 2  # the file really wraps
    q = features.euler_to_quaternion(angles, joint.order)
    assert np.all(np.einsum("ij,ij->i", q[1:], q[:-1]) >= 0)
    assert np.abs(np.diff(q, axis=0))[wraps].max() < 0.1
    # and they are the same rotations, frame by frame
    back = Rotation.from_quat(q[:, [1, 2, 3, 0]])
    original = features.to_rotation(angles, joint.order)
    np.testing.assert_allclose((back.inv() * original).magnitude(), 0, atol=1e-9)


def _wxyz(r: Rotation) -> np.ndarray:
    return r.as_quat()[:, [3, 0, 1, 2]]


def _turns(q: np.ndarray) -> np.ndarray:
    """Degrees each row of (w, x, y, z) turns from the one before."""
    return np.degrees(2 * np.arccos(np.clip(np.abs(np.einsum("ij,ij->i", q[1:], q[:-1])), 0, 1)))


def test_a_bone_flipped_half_a_turn_for_some_frames_reads_as_if_it_never_flipped() -> None:
    turning = Rotation.from_rotvec(np.outer(np.arange(120) * 0.03, [0.6, 0.0, 0.8]))
    flipped = turning.as_quat()
    flip = Rotation.from_euler("x", 180, degrees=True)
    flipped[40:50] = (flip * turning[40:50]).as_quat()  # the recording turns it over, and back
    flipped[90:] = (flip * turning[90:]).as_quat()  # and over again, to the end
    want = features.bone_features(_wxyz(turning), "QUATERNION")
    got = features.bone_features(flipped[:, [3, 0, 1, 2]], "QUATERNION")
    assert np.count_nonzero(_turns(flipped[:, [3, 0, 1, 2]]) > 170) == 3
    np.testing.assert_allclose(got, want, atol=1e-9)  # it kept turning at its own pace


def test_fast_turns_below_the_flip_limit_are_motion() -> None:
    fast = _wxyz(Rotation.from_rotvec(np.outer(np.arange(60), [np.radians(140), 0.0, 0.0])))
    np.testing.assert_array_equal(features.bone_features(fast, "QUATERNION"), features.continuous_quaternions(fast))


def test_real_thumb_flips_are_undone() -> None:
    """131_01's RThumb turns by about 180 degrees in one frame eight times (four flips and four returns)."""
    take = bvh.read(DATA / "131_01.bvh")
    joint = next(j for j in take.joints if j.name == "RThumb")
    rotation = features.to_rotation(take.rotations(joint), joint.order)
    steps = np.degrees((rotation[1:] * rotation[:-1].inv()).magnitude())
    assert np.count_nonzero(steps > features.FLIP_DEGREES) == 8
    turns = _turns(features.bone_features(take.rotations(joint), joint.order))
    assert turns.max() < 60  # what is left is the wrist's own fast turn near frame 236
    # between flips the bone's path is only turned as a whole: every step keeps its size
    np.testing.assert_allclose(turns[steps < features.FLIP_DEGREES], steps[steps < features.FLIP_DEGREES], atol=1e-6)


@pytest.mark.parametrize("path", BVH_FILES, ids=lambda p: p.name)
def test_quaternion_features_jump_no_more_than_euler(path) -> None:
    bones = bvh.read(path).bones()
    q = features.stack(bones, "quaternion")
    e = features.stack(bones, "euler")
    assert features.jump_count(q, 0.5) <= features.jump_count(e, 0.5)


def test_axis_angle_and_quaternion_modes_agree_with_euler() -> None:
    rng = np.random.default_rng(3)
    rot = Rotation.from_euler("xyz", rng.uniform(-1, 1, size=(30, 3)))
    expected = features.bone_features(rot.as_euler("xyz"), "XYZ")
    quat = rot.as_quat()[:, [3, 0, 1, 2]] * 2.5  # unnormalised on purpose
    rv = rot.as_rotvec()
    angle = np.linalg.norm(rv, axis=1, keepdims=True)
    axis_angle = np.hstack([angle, rv / angle])
    np.testing.assert_allclose(features.bone_features(quat, "QUATERNION"), expected, atol=1e-12)
    np.testing.assert_allclose(features.bone_features(axis_angle, "AXIS_ANGLE"), expected, atol=1e-12)


def test_unknown_rotation_mode_and_bad_shapes_are_named() -> None:
    with pytest.raises(ValueError, match="unsupported rotation mode 'XXY'"):
        features.bone_features(np.zeros((5, 3)), "XXY")
    with pytest.raises(ValueError, match="needs 4 values"):
        features.bone_features(np.zeros((5, 3)), "QUATERNION")
    with pytest.raises(ValueError, match="zero length"):
        features.bone_features(np.zeros((5, 4)), "QUATERNION")


def test_euler_mode_unwraps_each_channel() -> None:
    a = np.c_[np.linspace(0, 4 * np.pi, 100) % (2 * np.pi) - np.pi, np.zeros(100), np.zeros(100)]
    out = features.bone_features(a, "XYZ", "euler")
    assert np.abs(np.diff(out[:, 0])).max() < 0.2


def test_filter_is_zero_phase() -> None:
    x = np.zeros((301, 1))
    x[150] = 1.0
    x[140:161, 0] += np.hanning(21)
    y = lowpass.lowpass(x, 60, 3.0, 5)
    assert int(np.argmax(y[:, 0])) == 150
    np.testing.assert_allclose(y[:150, 0], y[151:, 0][::-1], atol=1e-6 * y.max())


def test_filter_removes_high_frequencies_and_keeps_low() -> None:
    t = np.arange(600) / 60.0
    low, high = np.sin(2 * np.pi * 0.5 * t), np.sin(2 * np.pi * 20 * t)
    y = lowpass.lowpass(np.c_[low + high], 60, 3.0, 5)[:, 0]
    assert np.abs(y[60:-60] - low[60:-60]).max() < 0.01


@pytest.mark.parametrize("frames", [3, 4, 10, 18, 19, 200])
def test_short_sequences_are_filtered(frames: int) -> None:
    """Takes up to scipy's default padding (18 rows for order 5) are padded as far as they allow; longer ones
    get scipy's own default."""
    X = np.cumsum(np.random.default_rng(frames).normal(size=(frames, 2)), axis=0)
    sos = lowpass.design(60.0, 3.0, 5)
    if frames <= 18:
        with pytest.raises(ValueError):
            signal.sosfiltfilt(sos, X, axis=0)  # what the padding rule saves the user from
        want = signal.sosfiltfilt(sos, X, axis=0, padlen=frames - 1)
    else:
        want = signal.sosfiltfilt(sos, X, axis=0)
    np.testing.assert_array_equal(lowpass.lowpass(X, 60.0, 3.0, 5), want)


@pytest.mark.parametrize(
    ("cutoff", "message"), [(30.0, "Nyquist"), (45.0, "Nyquist"), (0.0, "between"), (-1.0, "between")]
)
def test_cutoff_outside_zero_to_nyquist_is_rejected(cutoff: float, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        core.segment(np.random.default_rng(0).normal(size=(50, 3)), 60.0, cutoff_hz=cutoff)


def test_pca_keeps_fewest_components_reaching_the_share() -> None:
    rng = np.random.default_rng(4)
    scales = np.array([10.0, 5.0, 2.0, 1.0, 0.5])
    basis = np.linalg.qr(rng.normal(size=(8, 8)))[0][:5]
    X = (rng.normal(size=(5000, 5)) * scales) @ basis
    share = np.cumsum(scales**2) / np.sum(scales**2)
    for target in (0.5, 0.8, 0.95, 0.999):
        r = pca.reduce(X, target)
        expected = int(np.argmax(share >= target)) + 1
        assert abs(r.components - expected) <= (1 if abs(share[expected - 1] - target) < 0.02 else 0)
        assert r.explained >= target - 1e-9
        assert r.Z.shape == (5000, r.components)
    assert pca.reduce(X, 0.8).components == 2  # 100 + 25 of 130.25 = 0.96 > 0.8 > 0.77


def test_pca_matches_svd_of_centred_rows() -> None:
    X = np.random.default_rng(5).normal(size=(300, 6)) @ np.diag([5, 4, 3, 2, 1, 0.5])
    r = pca.reduce(X, 0.8)
    U, s, _ = np.linalg.svd(X - X.mean(0), full_matrices=False)
    np.testing.assert_allclose(np.abs(r.Z), np.abs(U[:, : r.components] * s[: r.components]), atol=1e-8)


def test_constant_input_keeps_one_component_and_has_no_boundaries() -> None:
    seg = core.segment(np.ones((100, 7)), 60.0)
    assert seg.components == 1
    assert seg.boundaries.size == 0
    assert seg.segments == [(0, 99)]


def test_cosine_distance_range_and_zero_norm_rule() -> None:
    a = np.array([[1.0, 0], [1, 0], [1, 0], [0, 0], [1e-13, 0]])
    b = np.array([[1.0, 0], [0, 1], [-1, 0], [1, 0], [1, 0]])
    np.testing.assert_allclose(cosine.distance(a, b), [0, 1, 2, 1, 1])
    V = cosine.velocities(np.array([[0.0, 0], [1, 0], [1, 1]]))
    np.testing.assert_array_equal(V, [[1, 0], [0, 1]])


def test_match_is_one_to_one() -> None:
    m = evaluate.match([10, 11, 12, 50], [11, 100], tolerance=5)
    assert (m.matched, m.precision, m.recall) == (1, 0.25, 0.5)
    assert m.f1 == pytest.approx(2 * 0.25 * 0.5 / 0.75)
    # greedy-by-prediction would pair 8 with 12 and lose 5; the sweep keeps both
    assert evaluate.match([8, 15], [5, 12], tolerance=3).matched == 2
    assert evaluate.match([], [], 10).f1 == 1.0
    assert evaluate.match([], [3], 10).f1 == 0.0
    assert evaluate.frames_tolerance(120) == 20


@pytest.mark.parametrize(
    ("features_", "fps", "message"),
    [
        (np.zeros(10), 60, "2-D"),
        (np.zeros((2, 3)), 60, "at least 3 frames"),
        (np.zeros((10, 0)), 60, "no columns"),
        (np.r_[np.zeros((5, 2)), [[np.nan, 0]]], 60, "NaN or infinite .* frame 5"),
        (np.r_[np.zeros((5, 2)), [[0, np.inf]]], 60, "NaN or infinite"),
        (np.r_[np.full((5, 2), 1e308), [[np.inf, -np.inf]]], 60, "2 NaN or infinite"),  # the sum overflows too
        (np.zeros((10, 2)), 0, "fps must be a positive"),
        (np.zeros((10, 2)), -30, "fps must be a positive"),
        ([["a", "b"]] * 5, 60, "numeric"),
    ],
)
def test_bad_input_is_rejected_with_a_reason(features_, fps, message) -> None:
    with pytest.raises(ValueError, match=message):
        core.segment(features_, fps)


def test_huge_finite_values_are_not_taken_for_infinities() -> None:
    X = np.full((5, 2), 1e308)  # its sum overflows
    assert core.checks.as_trajectory(X) is X


def test_unknown_method_and_variance_are_rejected() -> None:
    X = np.random.default_rng(0).normal(size=(50, 3))
    with pytest.raises(ValueError, match="unknown method 'kmeans'"):
        core.segment(X, 60, method="kmeans")
    with pytest.raises(ValueError, match="variance must lie between"):
        core.segment(X, 60, variance=1.5)


@pytest.mark.parametrize("method", core.METHODS)
def test_segment_returns_a_consistent_segmentation(method: str) -> None:
    take = bvh.read(DATA / "131_03.bvh")
    seg = core.segment(features.stack(take.bones()), take.fps, method=method)
    b = seg.boundaries
    assert b.size > 0 and np.all(np.diff(b) > 0) and b[0] >= 1 and b[-1] <= seg.frames - 2
    assert seg.segments[0][0] == 0 and seg.segments[-1][1] == seg.frames - 1
    assert all(x[1] == y[0] for x, y in zip(seg.segments, seg.segments[1:]))
    assert 0.8 <= seg.explained_variance <= 1.0
    assert {"lowpass", "pca", method, "total"} <= set(seg.timings)
    assert seg.method == method and seg.fps == take.fps


def test_velocity_baseline_cuts_once_per_pause() -> None:
    t = np.arange(600) / 60.0
    speed = np.abs(np.sin(np.pi * t / 2.0))  # rests at t = 2, 4, 6, 8 s
    Z = np.c_[np.cumsum(speed), np.zeros(600)]
    b = core.baselines.velocity_boundaries(Z)
    np.testing.assert_allclose(b, [120, 240, 360, 480], atol=2)


def minimum_jerk_strokes(points: list[tuple[float, float]], frames: int, bend: float) -> np.ndarray:
    s = np.linspace(0, 1, frames, endpoint=False)
    tau = 10 * s**3 - 15 * s**4 + 6 * s**5
    out = []
    for p0, p1 in zip(np.array(points[:-1], float), np.array(points[1:], float)):
        d = p1 - p0
        out.append(p0 + tau[:, None] * d + bend * np.sin(np.pi * tau)[:, None] * np.array([-d[1], d[0]]))
    return np.concatenate(out)


def test_curvature_baseline_finds_corners_between_curved_strokes() -> None:
    Z = minimum_jerk_strokes([(0, 0), (1, 0), (1, 1), (0, 1)], 60, bend=0.1)
    np.testing.assert_allclose(core.baselines.curvature_boundaries(Z, 60.0), [60, 120], atol=1)


def test_hcc_cuts_reversals_but_merges_right_angles() -> None:
    Z = minimum_jerk_strokes([(0, 0), (1, 0), (1, 1), (0, 1)], 60, bend=0.1)
    np.testing.assert_array_equal(core.hcc.boundaries(Z), [120])  # the only turn above 90 degrees


def test_channels_that_never_move_change_nothing() -> None:
    """Constant channels (CMU files hold many) are left out of filter and PCA without changing the result."""
    take = bvh.read(BVH_FILES[0])
    X = features.stack(take.bones(), "quaternion")
    padded = np.c_[np.full((len(X), 3), 0.25), X, np.zeros((len(X), 2))]
    a, b = core.segment(X, take.fps), core.segment(padded, take.fps)
    assert a.components == b.components
    np.testing.assert_array_equal(a.boundaries, b.boundaries)


@pytest.mark.parametrize("name", ["12_01", "131_02", "01_01"])
def test_the_roots_travel_counts_as_one_bone_and_does_not_swamp_the_rotations(name: str) -> None:
    """A walk travels metres while each joint turns a little: as it stands the travel is nearly all the
    variance and the take is one straight principal component with no cut; weighed as one bone's turning,
    the take keeps about as many cuts as its rotations alone give."""
    take = bvh.read(DATA / f"{name}.bvh")
    X = core.features.stack(take.bones())
    root = take.joints[0]
    location = take.motion[:, [root.column + i for i, c in enumerate(root.channels) if c.endswith("position")]]
    alone = core.segment(X, take.fps).boundaries.size
    raw = core.segment(np.hstack([X, location]), take.fps)
    weighed = core.segment(np.hstack([X, core.features.root_location(location, X)]), take.fps)
    assert raw.components == 1 and raw.boundaries.size < 0.8 * alone
    assert abs(weighed.boundaries.size - alone) <= 0.2 * alone
