"""HCC's heap loop must equal the literal transcription of the paper at every threshold, and its levels must say so."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mocapseg import core
from mocapseg.core import features, hcc
from mocapseg.dev import bvh, oracle
from testdata import BVH_FILES

THRESHOLDS = (0.3, 1.0, 1.7)


@st.composite
def trajectories(draw, max_rows: int = 3000, max_k: int = 12) -> np.ndarray:
    """A trajectory built from drawn pieces, so a failure shrinks to a few short pieces in few dimensions.

    Pieces: strokes (one direction of small integers), holds (zero
    velocity), cusps (a stroke straight back) and walks (random integer
    steps).  Integer rows keep every sum exact, so distances that tie in
    exact arithmetic (equal strokes, right angles at the threshold, holds)
    tie bit for bit in the loop and in the oracle alike; a noisy take adds
    Gaussian noise to every step instead, where ties have no weight.
    """
    k = draw(st.integers(1, max_k))
    direction = st.lists(st.integers(-3, 3), min_size=k, max_size=k)
    kinds = st.sampled_from(["stroke", "hold", "cusp", "walk"])
    pieces = draw(st.lists(st.tuples(kinds, st.integers(1, max_rows // 4), direction), min_size=1, max_size=12))
    noise = draw(st.sampled_from([0.0, 0.0, 0.05, 1.0]))
    rng = np.random.default_rng(draw(st.integers(0, 2**16)))
    steps = []
    for kind, length, d in pieces:
        v = np.array(d, dtype=np.float64)
        if kind == "stroke":
            steps.append(np.repeat(v[None], length, axis=0))
        elif kind == "hold":
            steps.append(np.zeros((length, k)))
        elif kind == "cusp":
            half = max(1, length // 2)
            steps.append(np.concatenate([np.repeat(v[None], half, axis=0), np.repeat(-v[None], half, axis=0)]))
        else:
            steps.append(rng.integers(-2, 3, size=(length, k)).astype(np.float64))
    V = np.concatenate([*steps, np.ones((2, k))])[: max_rows - 1]
    V += noise * rng.normal(size=V.shape)
    return np.concatenate([np.zeros((1, k)), np.cumsum(V, axis=0)])


def assert_levels_equal_the_oracle(Z: np.ndarray) -> None:
    level = hcc.levels(Z)
    assert level.shape == (len(Z),) and level[0] == level[-1] == 0
    assert np.all((level >= 0) & (level <= 2))
    for t in THRESHOLDS:
        want = oracle.boundaries(Z, t)
        np.testing.assert_array_equal(np.flatnonzero(level > t), want, err_msg=f"levels at threshold {t}")
        np.testing.assert_array_equal(hcc.boundaries(Z, t), want, err_msg=f"boundaries at threshold {t}")


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(Z=trajectories(max_rows=300))
def test_levels_and_boundaries_equal_the_oracle_on_short_trajectories(Z: np.ndarray) -> None:
    assert_levels_equal_the_oracle(Z)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(Z=trajectories(max_rows=3000, max_k=6))
def test_levels_and_boundaries_equal_the_oracle_on_long_trajectories(Z: np.ndarray) -> None:
    assert_levels_equal_the_oracle(Z)


@pytest.mark.parametrize("path", BVH_FILES, ids=lambda p: p.name)
@pytest.mark.parametrize("representation", features.REPRESENTATIONS)
def test_levels_equal_the_oracle_on_real_takes(path, representation: str) -> None:
    take = bvh.read(path)
    Z = core.segment(features.stack(take.bones(), representation), take.fps).trajectory
    assert hcc.boundaries(Z).size > 0
    assert_levels_equal_the_oracle(Z)


def test_long_trajectories_stay_exact() -> None:
    """Far from the origin in time and space, the per-cluster sums must not drift from the oracle."""
    rng = np.random.default_rng(3)
    Z = core.lowpass.lowpass(np.cumsum(rng.normal(size=(4000, 3)), axis=0), 60.0, 3.0, 5) + 1e3
    np.testing.assert_array_equal(hcc.boundaries(Z), oracle.boundaries(Z))


def test_boundaries_come_back_sorted_and_inside_the_take() -> None:
    rng = np.random.default_rng(5)
    Z = np.cumsum(rng.normal(size=(400, 3)), axis=0)
    b = hcc.boundaries(Z)
    assert np.all(np.diff(b) > 0) and b[0] >= 1 and b[-1] <= len(Z) - 2


def test_clusters_cover_every_row_and_meet_at_more_than_right_angles() -> None:
    rng = np.random.default_rng(7)
    turns = np.sort(rng.choice(np.arange(1, 500), size=30, replace=False))
    v = rng.normal(size=(31, 3))[np.searchsorted(turns, np.arange(500), side="right")]
    Z = np.cumsum(v + 0.05 * rng.normal(size=(500, 3)), axis=0)
    spans = hcc.clusters(Z)
    assert spans[0][0] == 0 and spans[-1][1] == len(Z) - 1
    assert all(a[1] == b[0] for a, b in itertools.pairwise(spans))
    slopes = hcc.slopes(Z, [0, *(b for _, b in spans)])
    assert np.all(core.cosine.adjacent(slopes) > 1.0)


def test_slopes_are_least_squares_fits() -> None:
    Z = np.random.default_rng(1).normal(size=(30, 3))
    edges = [0, 1, 7, 29]
    for (a, b), got in zip(itertools.pairwise(edges), hcc.slopes(Z, edges)):
        t = np.arange(a, b + 1)
        want = np.polyfit(t, Z[a : b + 1], 1)[0]
        np.testing.assert_allclose(got, want, atol=1e-12)


def test_reversals_are_cut_and_straight_lines_are_not() -> None:
    assert hcc.boundaries(np.c_[np.arange(50.0), np.zeros(50)]).size == 0
    zigzag = np.c_[np.concatenate([np.arange(10.0), 8 - np.arange(9.0), 1 + np.arange(9.0)]), np.zeros(28)]
    np.testing.assert_array_equal(hcc.boundaries(zigzag), [9, 18])
    level = hcc.levels(zigzag)
    assert level[9] == level[18] == 2.0  # a straight reversal: the largest cosine distance there is


def limits_and_starts(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Per-row thresholds (walls, HCC+'s turn limit, the paper's, free merges) and a coarser start partition."""
    limit = rng.choice([-1.0, 0.3, 1.0, 2.0], size=n, p=[0.1, 0.2, 0.6, 0.1])
    start = np.unique(np.r_[0, rng.integers(0, n - 1, size=max(1, n // 7))])
    return limit, start


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(Z=trajectories(max_rows=300, max_k=4), seed=st.integers(0, 2**16))
def test_per_row_thresholds_and_start_partitions_equal_the_oracle(Z: np.ndarray, seed: int) -> None:
    """HCC+ drives the same loop with a threshold per row and coarser starting clusters."""
    limit, start = limits_and_starts(np.random.default_rng(seed), len(Z))
    np.testing.assert_array_equal(hcc.boundaries(Z, limit), oracle.boundaries(Z, limit))
    np.testing.assert_array_equal(hcc.boundaries(Z, limit, start), oracle.boundaries(Z, limit, start))
    # starting from HCC's own final clusters changes nothing
    firsts = [a for a, _ in hcc.clusters(Z)]
    np.testing.assert_array_equal(hcc.boundaries(Z, 1.0, firsts), hcc.boundaries(Z))


def test_thresholds_and_starts_are_checked() -> None:
    Z = np.cumsum(np.random.default_rng(0).normal(size=(20, 2)), axis=0)
    with pytest.raises(ValueError, match="one value per row"):
        hcc.boundaries(Z, np.ones(5))
    with pytest.raises(ValueError, match="start rows must begin at 0"):
        hcc.boundaries(Z, 1.0, [3, 8])
