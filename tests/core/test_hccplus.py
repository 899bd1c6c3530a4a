"""HCC+ fixes what the benchmark shows HCC missing, and stays a well-formed segmentation."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mocapseg import core
from mocapseg.core import features, hcc, hccplus, lowpass
from mocapseg.dev import bvh, oracle
from testdata import DATA

FPS = 60.0


def min_jerk_path(points, frames=60, hold=0, noise=0.0, seed=0) -> tuple[np.ndarray, list[int]]:
    """Strokes between ``points`` (minimum-jerk), with ``hold`` frames of rest between them.

    Half a second of rest at both ends keeps the filter's edge ringing out of the strokes.
    """
    s = np.linspace(0, 1, frames, endpoint=False)
    tau = 10 * s**3 - 15 * s**4 + 6 * s**5
    points = np.asarray(points, dtype=float)
    pad = int(FPS / 2)
    parts, truth, t = [np.repeat(points[:1], pad, axis=0)], [], pad
    for p0, p1 in itertools.pairwise(points):
        parts.append(p0 + tau[:, None] * (p1 - p0))
        t += frames
        if hold:
            parts.append(np.repeat(p1[None], hold, axis=0))
            truth.append(t + hold // 2)
            t += hold
        else:
            truth.append(t)
    parts.append(np.repeat(points[-1:], pad, axis=0))
    Z = np.concatenate(parts)
    Z += np.random.default_rng(seed).normal(scale=noise, size=Z.shape)
    return lowpass.lowpass(Z, FPS, 3.0, 5), truth[:-1]


def test_a_hold_is_cut_once_where_hcc_cuts_it_to_pieces() -> None:
    Z, truth = min_jerk_path([(0, 0, 0), (1, 0, 0), (0, 1, 0.2), (1, 1, 1)], hold=30, noise=1e-3)
    plain = hcc.boundaries(Z)
    plus = hccplus.boundaries(Z, FPS)
    assert len(plain) > 2 * len(truth)  # the noise at rest points anywhere
    assert len(plus) == len(truth)
    np.testing.assert_allclose(plus, truth, atol=3)


def test_turns_below_ninety_degrees_are_found_at_bends() -> None:
    # three strokes, each turning 60 degrees from the last: HCC merges them all
    angles = np.radians([0, 60, 120])
    points = np.cumsum(np.r_[[[0, 0]], np.c_[np.cos(angles), np.sin(angles)]], axis=0)
    Z, truth = min_jerk_path(points, frames=80)
    plain = hcc.boundaries(Z)
    assert np.abs(plain - truth[0]).min() > 10  # HCC merges the first two strokes
    np.testing.assert_allclose(hccplus.boundaries(Z, FPS), truth, atol=3)


def test_straight_motion_and_rest_give_nothing() -> None:
    Z, _ = min_jerk_path([(0, 0), (3, 0)], frames=200)
    assert hccplus.boundaries(Z, FPS).size == 0
    assert hccplus.boundaries(np.zeros((50, 3)), FPS).size == 0


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(3, 400), k=st.integers(1, 4))
def test_boundaries_are_sorted_unique_and_in_range(seed: int, n: int, k: int) -> None:
    Z = lowpass.lowpass(np.cumsum(np.random.default_rng(seed).normal(size=(n, k)), axis=0), FPS, 3.0, 5)
    b = hccplus.boundaries(Z, FPS)
    assert np.all(np.diff(b) > 0)
    assert b.size == 0 or (b[0] >= 1 and b[-1] <= n - 2)


def test_is_a_method_of_segment() -> None:
    Z, _truth = min_jerk_path([(0, 0, 0), (1, 0, 0), (0, 1, 0.2)], hold=30, noise=1e-3)
    seg = core.segment(Z, FPS, method="hcc+")
    assert seg.method == "hcc+" and "hcc+" in seg.timings
    with pytest.raises(ValueError, match="unknown method"):
        core.segment(Z, FPS, method="hcc++")


@pytest.mark.parametrize("name", ["131_03", "131_02"])
def test_equals_its_rules_written_out_over_the_literal_hcc_on_long_takes(name: str) -> None:
    take = bvh.read(DATA / f"{name}.bvh")
    seg = core.segment(features.stack(take.bones()), take.fps, method="hcc+")
    Z = seg.trajectory
    assert len(Z) > 1000
    np.testing.assert_array_equal(seg.boundaries, oracle.hccplus_boundaries(Z, take.fps))
    for threshold in (0.5, 1.5):
        np.testing.assert_array_equal(
            hccplus.boundaries(Z, take.fps, threshold=threshold),
            oracle.hccplus_boundaries(Z, take.fps, threshold=threshold),
        )
