"""The fast HCC must equal the literal transcription of the paper, and behave like a segmentation."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import core
from core import bvh, features, hcc, hcc_batches, hcc_naive, hcc_walls
from testdata import BVH_FILES


def trajectory(seed: int, n: int, k: int, kind: str) -> np.ndarray:
    rng = np.random.default_rng(seed)
    if kind == "walk":
        return np.cumsum(rng.normal(size=(n, k)), axis=0)
    if kind == "smooth":
        return core.lowpass.lowpass(np.cumsum(rng.normal(size=(n, k)), axis=0), 60.0, 3.0, 5)
    if kind == "plateaus":  # held poses: runs of zero velocity
        steps = rng.normal(size=(n, k)) * (rng.random((n, 1)) < 0.4)
        return np.cumsum(steps, axis=0)
    if kind == "piecewise":  # straight strokes with noise
        turns = np.sort(rng.choice(np.arange(1, n), size=max(1, n // 15), replace=False))
        dirs = rng.normal(size=(len(turns) + 1, k))
        v = dirs[np.searchsorted(turns, np.arange(n), side="right")]
        return np.cumsum(v + 0.05 * rng.normal(size=(n, k)), axis=0)
    raise AssertionError(kind)


KINDS = st.sampled_from(["walk", "smooth", "plateaus", "piecewise"])
#: the random trajectories the fast HCC and its batches are held to the oracle on
RANDOM_TRAJECTORIES = {
    "seed": st.integers(0, 2**32 - 1),
    "n": st.integers(3, 300),
    "k": st.integers(1, 6),
    "kind": KINDS,
}


@settings(max_examples=200, deadline=None)
@given(**RANDOM_TRAJECTORIES)
def test_fast_equals_oracle_on_random_trajectories(seed: int, n: int, k: int, kind: str) -> None:
    Z = trajectory(seed, n, k, kind)
    np.testing.assert_array_equal(hcc.boundaries(Z), hcc_naive.boundaries(Z))


@pytest.mark.parametrize("path", BVH_FILES, ids=lambda p: p.name)
@pytest.mark.parametrize("representation", features.REPRESENTATIONS)
def test_fast_equals_oracle_on_real_takes(path, representation: str) -> None:
    take = bvh.read(path)
    Z = core.segment(features.stack(take.bones(), representation), take.fps).trajectory
    fast = hcc.boundaries(Z)
    assert len(fast) > 0
    np.testing.assert_array_equal(fast, hcc_naive.boundaries(Z))


@settings(max_examples=100, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(3, 400), k=st.integers(1, 5))
def test_boundaries_are_sorted_unique_in_range_and_deterministic(seed: int, n: int, k: int) -> None:
    Z = trajectory(seed, n, k, "walk")
    b = hcc.boundaries(Z)
    assert b.dtype == np.int64
    assert np.all(np.diff(b) > 0)
    assert b.size == 0 or (b[0] >= 1 and b[-1] <= n - 2)
    np.testing.assert_array_equal(b, hcc.boundaries(Z.copy()))


def test_clusters_cover_every_row_and_end_at_right_angles() -> None:
    Z = trajectory(7, 500, 3, "piecewise")
    spans = hcc.clusters(Z)
    assert spans[0][0] == 0 and spans[-1][1] == len(Z) - 1
    assert all(a[1] == b[0] for a, b in itertools.pairwise(spans))
    slopes = np.array([hcc_naive.slope(Z, a, b) for a, b in spans])
    assert np.all(core.cosine.adjacent(slopes) > 1.0)


def test_reversals_are_cut_and_straight_lines_are_not() -> None:
    assert hcc.boundaries(np.c_[np.arange(50.0), np.zeros(50)]).size == 0
    zigzag = np.c_[np.concatenate([np.arange(10.0), 8 - np.arange(9.0), 1 + np.arange(9.0)]), np.zeros(28)]
    np.testing.assert_array_equal(hcc.boundaries(zigzag), [9, 18])


def test_singleton_slope_is_the_velocity() -> None:
    Z = np.random.default_rng(1).normal(size=(5, 3))
    np.testing.assert_allclose(hcc_naive.slope(Z, 2, 3), Z[3] - Z[2])


def test_long_trajectories_stay_exact() -> None:
    """Far from the origin in time, centred statistics must not drift from the oracle."""
    Z = trajectory(3, 4000, 3, "smooth") + 1e3
    np.testing.assert_array_equal(hcc.boundaries(Z), hcc_naive.boundaries(Z))


def limits_and_starts(seed: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Per-row thresholds (walls, HCC+'s turn limit, the paper's, free merges) and a coarser start partition."""
    rng = np.random.default_rng(seed)
    limit = rng.choice([-1.0, 0.3, 1.0, 2.0], size=n, p=[0.1, 0.2, 0.6, 0.1])
    start = np.unique(np.r_[0, rng.integers(0, n - 1, size=max(1, n // 7))])
    return limit, start


@settings(max_examples=150, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(3, 200),
    k=st.integers(1, 4),
    kind=KINDS,
)
def test_per_row_thresholds_and_start_partitions_equal_the_oracle(seed: int, n: int, k: int, kind: str) -> None:
    """HCC+ drives the same clustering with a threshold per row and coarser starting clusters."""
    Z = trajectory(seed, n, k, kind)
    limit, start = limits_and_starts(seed, n)
    np.testing.assert_array_equal(hcc.boundaries(Z, limit), hcc_naive.boundaries(Z, limit))
    np.testing.assert_array_equal(hcc.boundaries(Z, limit, start), hcc_naive.boundaries(Z, limit, start))
    # starting from HCC's own final clusters changes nothing
    spans = hcc.clusters(Z)
    np.testing.assert_array_equal(hcc.boundaries(Z, 1.0, [a for a, _ in spans]), hcc.boundaries(Z))


def test_thresholds_are_checked() -> None:
    Z = trajectory(0, 20, 2, "walk")
    with pytest.raises(ValueError, match="one value per row"):
        hcc.boundaries(Z, np.ones(5))
    with pytest.raises(ValueError, match="start rows must begin at 0"):
        hcc.boundaries(Z, 1.0, [3, 8])


def batches_alone(Z: np.ndarray, threshold: float | np.ndarray = 1.0, start: np.ndarray | None = None) -> np.ndarray:
    """Boundaries from the vectorised phase run to the end, without the heap loop finishing it."""
    limit, starts = hcc._limits(threshold, len(Z)), hcc._start_partition(Z, start)
    return hcc_batches.merge(Z, limit, starts, min_batch=0)[1:]


@settings(max_examples=200, deadline=None)
@given(**RANDOM_TRAJECTORIES)
def test_batched_merges_alone_equal_the_oracle(seed: int, n: int, k: int, kind: str) -> None:
    Z = trajectory(seed, n, k, kind)
    np.testing.assert_array_equal(batches_alone(Z), hcc_naive.boundaries(Z))
    limit, start = limits_and_starts(seed, n)
    np.testing.assert_array_equal(batches_alone(Z, limit, start), hcc_naive.boundaries(Z, limit, start))


@pytest.mark.parametrize("path", BVH_FILES[:4], ids=lambda p: p.name)
def test_batched_merges_alone_equal_the_oracle_on_real_takes(path) -> None:
    take = bvh.read(path)
    Z = core.segment(features.stack(take.bones(), "quaternion"), take.fps).trajectory
    np.testing.assert_array_equal(batches_alone(Z), hcc_naive.boundaries(Z))


def test_the_heap_loop_takes_over_from_a_partial_batched_run() -> None:
    """Stopping the batches early leaves a partition HCC passes through; the heap loop finishes it exactly."""
    Z = trajectory(11, 3000, 4, "smooth")
    want = hcc_naive.boundaries(Z)
    reached = {}
    for min_batch in (0, hcc_batches.MIN_BATCH, 1e9):  # batches to the end, the default switch, heap loop only
        starts = hcc_batches.merge(Z, np.ones(len(Z)), np.arange(len(Z) - 1), min_batch=min_batch)
        reached[min_batch] = len(starts)
        spans = hcc._one_at_a_time(Z, [1.0] * len(Z), starts)
        np.testing.assert_array_equal([b for _, b in spans[:-1]], want)
    assert len(want) + 1 == reached[0] < reached[hcc_batches.MIN_BATCH] < reached[1e9] == len(Z) - 1


@settings(max_examples=150, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(3, 300),
    k=st.integers(1, 4),
    kind=KINDS,
    min_batch=st.sampled_from([0, hcc_batches.MIN_BATCH]),
)
def test_tentative_walls_equal_the_oracle(seed: int, n: int, k: int, kind: str, min_batch: float) -> None:
    """Every cusp a wall (however short the parts), the stretches around failed ones run again: still HCC's clusters."""
    Z = trajectory(seed, n, k, kind)
    limit, start = limits_and_starts(seed, n)
    for threshold, starts in ((np.ones(n), np.arange(n - 1)), (limit, start)):
        spans = hcc._walled(Z, threshold, starts, min_batch=min_batch, min_part=0)
        np.testing.assert_array_equal([b for _, b in spans[:-1]], hcc_naive.boundaries(Z, threshold, starts))


def test_a_wall_hcc_crosses_fails_its_check() -> None:
    """A turn of more than 90 degrees between two frames that HCC later merges across once the sides have grown."""
    up, right, back = [0.0, 1.0], [1.0, 0.0], [-0.5, 1.0]
    Z = np.cumsum([[0.0, 0.0], *[up] * 6, right, back, *[up] * 6], axis=0)
    f = 7  # where the step right (velocity 6) meets the step back (velocity 7): 117 degrees apart
    limit, starts = np.ones(len(Z)), np.arange(len(Z) - 1)
    assert f in hcc_walls.tentative(Z, limit, starts, min_part=0)
    assert f not in hcc_naive.boundaries(Z)
    _, left, right = hcc._run(Z, limit, starts, np.array([f]), hcc_batches.MIN_BATCH)
    assert hcc_walls.failed(Z, limit, np.array([f]), left, right).tolist() == [f]
    # the records may come in any order
    shuffle = np.random.default_rng(0).permutation
    assert hcc_walls.failed(Z, limit, np.array([f]), left[:, shuffle(left.shape[1])], right).tolist() == [f]
    spans = hcc._walled(Z, limit, starts, min_part=0)
    np.testing.assert_array_equal([b for _, b in spans[:-1]], hcc_naive.boundaries(Z))


def test_a_failed_wall_reruns_only_the_stretch_between_walls_that_held(monkeypatch: pytest.MonkeyPatch) -> None:
    """Three cusps; HCC crosses the middle one: the stretch between the outer two is run again on its own."""
    up, right, back, down = [0.0, 1.0], [1.0, 0.0], [-0.5, 1.0], [0.0, -1.0]
    steps = [*[up] * 6, *[down] * 6, *[up] * 6, right, back, *[up] * 6, *[down] * 6, *[up] * 6]
    Z = np.cumsum([[0.0, 0.0], *steps], axis=0)
    limit, starts = np.ones(len(Z)), np.arange(len(Z) - 1)
    walls = hcc_walls.tentative(Z, limit, starts, min_part=0)
    assert walls.tolist() == [6, 12, 19, 26, 32]
    stretches = []
    run_stretch = hcc._stretch

    def spy(*args):
        stretches.append(args[3:5])
        return run_stretch(*args)

    monkeypatch.setattr(hcc, "_stretch", spy)
    spans = hcc._walled(Z, limit, starts, min_part=0)
    assert stretches == [(12, 26)]
    np.testing.assert_array_equal([b for _, b in spans[:-1]], hcc_naive.boundaries(Z))


def test_euler_cusps_become_walls_that_hold_on_a_real_take() -> None:
    take = bvh.read(BVH_FILES[0])
    Z = core.segment(features.stack(take.bones(), "euler"), take.fps).trajectory
    assert len(Z) >= hcc_batches.MIN_ROWS
    walls = hcc_walls.tentative(Z, np.ones(len(Z)), np.arange(len(Z) - 1))
    assert walls.size > 0
    assert set(walls.tolist()) <= set(hcc_naive.boundaries(Z).tolist())
