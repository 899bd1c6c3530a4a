"""HCC+ cuts where the body rests or slows between movements, and is the paper's hierarchy from there."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mocapseg import core
from mocapseg.core import features, hcc, hccplus, lowpass
from mocapseg.core.baselines import speed
from mocapseg.core.settings import angle, threshold
from mocapseg.dev import bvh, oracle
from testdata import DATA

FPS = 60.0


def min_jerk_path(points, frames=60, hold=0, noise=0.0, seed=0, lead=12) -> tuple[np.ndarray, list[int]]:
    """Strokes between ``points`` (minimum-jerk), with ``hold`` frames of rest between two strokes (one number
    for every junction, or one per junction).

    ``lead`` frames of rest at both ends (0.2 s by default, too short
    to be cut) keep the filter's edge ringing out of the strokes.  The truth:
    the middle of each hold, or where two strokes touch.
    """
    s = np.linspace(0, 1, frames, endpoint=False)
    tau = 10 * s**3 - 15 * s**4 + 6 * s**5
    points = np.asarray(points, dtype=float)
    holds = [hold] * (len(points) - 2) if np.isscalar(hold) else list(hold)
    parts, truth, t = [np.repeat(points[:1], lead, axis=0)], [], lead
    for i, (p0, p1) in enumerate(itertools.pairwise(points)):
        parts.append(p0 + tau[:, None] * (p1 - p0))
        t += frames
        if i < len(holds) and holds[i]:
            parts.append(np.repeat(p1[None], holds[i], axis=0))
            truth.append(t + holds[i] // 2)
            t += holds[i]
        else:
            truth.append(t)
    parts.append(np.repeat(points[-1:], lead, axis=0))
    Z = np.concatenate(parts)
    Z += np.random.default_rng(seed).normal(scale=noise, size=Z.shape)
    return lowpass.lowpass(Z, FPS, 3.0, 5), truth[:-1]  # the last stroke's end is the take's


def overlapping(turn_degrees: float, overlap: float = 0.3, frames: int = 60) -> tuple[np.ndarray, int]:
    """Two unit strokes, the second starting ``overlap`` of a stroke before the first ends, turned by
    ``turn_degrees``: the body slows between them but never stops.  Returns the path and the overlap's middle."""
    a = np.radians(turn_degrees)
    steps = np.array([[1.0, 0.0], [np.cos(a), np.sin(a)]])
    starts = [20, 20 + round(frames * (1 - overlap))]  # 1/3 s of rest at both ends, too short to be cut
    n = starts[1] + frames + 20
    t = np.arange(n)[:, None]
    Z = sum(d * np.clip((tau := np.clip((t - s0) / frames, 0, 1)) ** 3 * (10 - 15 * tau + 6 * tau**2), 0, 1)
            for d, s0 in zip(steps, starts))  # fmt: skip
    return lowpass.lowpass(Z, FPS, 3.0, 5), (starts[1] + starts[0] + frames) // 2


def test_a_short_hold_is_cut_once_in_its_middle_where_hcc_cuts_it_to_pieces() -> None:
    Z, truth = min_jerk_path([(0, 0, 0), (1, 0, 0), (0, 1, 0.2), (1, 1, 1)], hold=12, noise=1e-3)
    plain = hcc.boundaries(Z)
    plus = hccplus.boundaries(Z, FPS)
    assert len(plain) > len(truth)
    np.testing.assert_allclose(plus, truth, atol=3)


def test_a_long_hold_is_a_primitive_cut_where_the_body_stops_and_starts_and_never_inside() -> None:
    hold = 90  # 1.5 s
    Z, truth = min_jerk_path([(0, 0, 0), (1, 0, 0), (1, 1, 0)], hold=hold, noise=1e-3)
    stop, start = truth[0] - hold // 2, truth[0] + hold // 2
    plus = hccplus.boundaries(Z, FPS)
    assert len(plus) == 2, plus
    np.testing.assert_allclose(plus, [stop, start], atol=6)
    seg = core.segment(Z, FPS)  # the default method, with the strength of each cut
    np.testing.assert_array_equal(seg.boundaries, hccplus.boundaries(seg.trajectory, FPS))
    np.testing.assert_array_equal(seg.strengths, [180.0, 180.0])  # the take's only rest: never removed


@pytest.mark.parametrize("stroke", [30, 60])
def test_a_half_second_pause_is_cut_at_both_ends_as_people_label_it(stroke: int) -> None:
    # each movement ends and starts where its speed is a tenth of its own peak, as people cut: within the
    # 1/6 s scored, for short strokes (0.5 s) and long ones (1 s) alike
    hold = 30
    Z, truth = min_jerk_path([(0, 0, 0), (1, 0, 0), (1, 1, 0)], frames=stroke, hold=hold, noise=1e-3)
    stop, start = truth[0] - hold // 2, truth[0] + hold // 2
    np.testing.assert_allclose(hccplus.boundaries(Z, FPS), [stop, start], atol=10)
    Z, truth = min_jerk_path([(0, 0, 0), (1, 0, 0), (1, 1, 0)], frames=stroke, hold=hold // 2, noise=1e-3)
    np.testing.assert_allclose(hccplus.boundaries(Z, FPS), truth, atol=3)  # half as long: one stop


def test_a_long_rest_at_the_start_is_cut_where_the_motion_starts_a_short_one_not() -> None:
    long, _ = min_jerk_path([(0, 0), (1, 0)], lead=90)
    short, _ = min_jerk_path([(0, 0), (1, 0)], lead=12)
    cuts = hccplus.boundaries(long, FPS)
    assert len(cuts) == 2 and abs(cuts[0] - 90) <= 6 and abs(cuts[1] - 150) <= 6
    assert hccplus.boundaries(short, FPS).size == 0


def test_a_dip_between_movements_that_turn_is_cut_one_that_goes_on_merges() -> None:
    turning, middle = overlapping(120.0)
    np.testing.assert_allclose(hccplus.boundaries(turning, FPS), [middle], atol=4)
    onwards, middle = overlapping(20.0, overlap=0.3)
    found = hccplus.cues(onwards, FPS)
    assert found.rests.size == found.stops.size == 0 and np.abs(found.dips - middle).min() <= 4  # it slows ...
    assert hccplus.boundaries(onwards, FPS, threshold=threshold(60.0)).size == 0  # ... but goes on the same way
    assert np.abs(hccplus.boundaries(onwards, FPS, threshold=threshold(10.0)) - middle).min() <= 4


def test_a_dip_that_nearly_stops_is_cut_whatever_the_direction() -> None:
    onwards, middle = overlapping(20.0, overlap=0.15)  # the speed falls to a sixth of its peak between them
    found = hccplus.cues(onwards, FPS)
    assert found.dips.size == 0 and np.abs(found.stops - middle).min() <= 4
    np.testing.assert_allclose(hccplus.boundaries(onwards, FPS, threshold=threshold(60.0)), [middle], atol=4)
    assert hccplus.boundaries(onwards, FPS, threshold=threshold(90.0)).size == 0  # a slowing, not a rest


def test_straight_motion_and_rest_give_nothing() -> None:
    Z, _ = min_jerk_path([(0, 0), (3, 0)], frames=120, lead=6)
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


@pytest.mark.parametrize("name", ["131_03", "131_02", "01_01"])
def test_its_levels_equal_the_literal_hcc_from_its_cues_at_every_threshold(name: str) -> None:
    take = bvh.read(DATA / f"{name}.bvh")
    seg = core.segment(features.stack(take.bones()), take.fps, method="hcc+")
    Z = seg.trajectory
    assert len(Z) > 1000
    np.testing.assert_array_equal(seg.boundaries, oracle.hccplus_boundaries(Z, take.fps, seg.settings.threshold))
    for degrees in (10.0, 30.0, 45.0, 90.0, 120.0, 150.0, 180.0):
        np.testing.assert_array_equal(
            seg.at(merge_angle=degrees).boundaries, oracle.hccplus_boundaries(Z, take.fps, threshold(degrees))
        )


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(3, 600), k=st.integers(1, 3), t=st.floats(0.0, 2.0))
def test_its_levels_equal_the_literal_hcc_on_random_walks(seed: int, n: int, k: int, t: float) -> None:
    walk = np.cumsum(np.random.default_rng(seed).normal(size=(n, k)), axis=0)
    Z = lowpass.lowpass(walk, FPS, 3.0, 5)
    np.testing.assert_array_equal(hccplus.boundaries(Z, FPS, threshold=t), oracle.hccplus_boundaries(Z, FPS, t))


def test_a_small_movement_ends_where_it_slows_to_a_tenth_of_its_own_peak() -> None:
    # a quarter-size stroke between two full ones: its slow start and end lie below the take's rest threshold
    Z, truth = min_jerk_path([(0, 0), (1, 0), (1, 0.25), (0, 0.25)], hold=12, noise=1e-4)
    np.testing.assert_allclose(hccplus.boundaries(Z, FPS), truth, atol=3)  # one cut per stop
    stops = hccplus.boundaries(Z, FPS, edge=0.0)  # the movements' ends where the take's threshold says
    assert len(stops) > len(truth)


def test_each_rest_says_where_the_movements_beside_it_end_and_start() -> None:
    Z, _ = min_jerk_path([(0, 0), (1, 0), (1, 0.5)], hold=30, noise=1e-4)
    s = speed(Z)
    _, spans = hccplus.rests(s, FPS)
    inner = [span for span in spans if 0 < span[0] and span[1] < len(s) - 1]
    assert len(inner) == 1
    a, b, end, start = inner[0]
    first, second = s[:a], s[b + 1 :]
    # each is cut at the slow row next to where its stroke moves at a tenth of its own peak or more
    assert s[end - 1] >= 0.1 * first.max() > s[end]
    assert s[start + 1] >= 0.1 * second.max() > s[start]
    # the second, half-size stroke starts inside what the take's threshold calls rest: its own peak says where
    assert a <= end < start < b


def pauses(holds: list[int], seed: int = 0) -> np.ndarray:
    """Strokes turning by 90 degrees with these holds (frames) between them, lightly noisy."""
    points = [(0, 0)]
    for i in range(len(holds) + 1):
        x, y = points[-1]
        points.append((x + (i % 2 == 0), y + (i % 2 == 1)))
    return min_jerk_path(points, hold=holds, noise=1e-4, seed=seed)[0]


def test_every_cut_has_a_finite_strength_a_rest_by_its_length_a_slowing_below_every_rest() -> None:
    Z = pauses([6, 30, 120, 60])  # a brief stop, a half-second pause, two seconds, one second
    seg = core.segment(Z, FPS)
    rests = seg.strengths[seg.strengths > 90]
    assert np.all(np.isfinite(seg.strengths)) and seg.strengths.max() == 180.0
    assert len(rests) >= 6  # three pauses, each cut at both ends
    found = hccplus.cues(Z, FPS)
    order = np.argsort(found.rest_rows)
    strengths = angle(hccplus.rest_levels(found.rest_rows)[order])
    assert np.all(np.diff(strengths) >= 0) and strengths[0] < strengths[-1] == 180.0  # longer rests are stronger
    slowings = seg.at(merge_angle=0.0).strengths
    assert slowings[slowings <= 90].size == 0 or slowings[slowings <= 90].max() < rests.min()


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), holds=st.lists(st.integers(0, 150), min_size=1, max_size=6),
       angles=st.lists(st.floats(0.0, 180.0), min_size=2, max_size=6, unique=True))  # fmt: skip
def test_a_coarser_granularity_keeps_a_subset_of_the_cuts(seed: int, holds: list[int], angles: list[float]) -> None:
    seg = core.segment(pauses(holds, seed), FPS)
    kept = [set(seg.at(merge_angle=a).boundaries.tolist()) for a in sorted(angles)]
    assert all(coarse <= fine for fine, coarse in itertools.pairwise(kept))


def test_the_coarsest_end_keeps_only_the_longest_rest() -> None:
    Z = pauses([30, 150, 60, 12])  # the two-second pause is the longest
    seg = core.segment(Z, FPS)
    coarsest = seg.at(merge_angle=180.0).boundaries
    pause_start = 12 + 2 * 60 + 30  # the second pause, from the end of the second stroke
    assert len(coarsest) == 2
    np.testing.assert_allclose(coarsest, [pause_start, pause_start + 150], atol=10)
    assert set(coarsest.tolist()) <= set(seg.boundaries.tolist())
    assert len(seg.at(merge_angle=0.0).boundaries) >= len(seg.boundaries) > len(seg.at(merge_angle=120.0).boundaries)


def test_the_paper_hcc_keeps_its_right_angle() -> None:
    Z = pauses([30, 150])
    seg = core.segment(Z, FPS, method="hcc")
    np.testing.assert_array_equal(seg.boundaries, hcc.boundaries(seg.trajectory, 1.0))
    assert seg.settings.angle == 90.0


def test_a_resting_start_is_cut_where_the_motion_starts_not_at_a_later_dip() -> None:
    # 131_03 stands nearly still for 0.4 s, stirs, sets off at about frame 100, and at frame ~200 slows to below
    # a tenth of the hop's peak speed that follows: the motion starts where the rest ends, not at that slowing
    take = bvh.read(DATA / "131_03.bvh")
    seg = core.segment(features.stack(take.bones()), take.fps)
    s = speed(seg.trajectory)
    slowing = 150 + int(np.argmin(s[150:230]))
    assert abs(slowing - 200) <= 5
    assert 0.4 * take.fps < seg.boundaries[0] < 1.1 * take.fps < slowing
    assert seg.strengths[0] > 90  # a rest


def test_the_pause_setting_moves_a_pause_from_one_cut_to_two() -> None:
    """A hold of 0.4 s between two strokes: cut once, in its middle, with a pause longer than it (as subject 2
    marks it), and at both ends with a shorter one (as subject 1 and the default do); a coarser granularity
    keeps a subset of the cuts either way."""
    Z, truth = min_jerk_path([(0, 0, 0), (1, 0, 0), (1, 1, 0)], hold=24, noise=1e-3)
    stop, start = truth[0] - 12, truth[0] + 12
    both = core.segment(Z, FPS, pause=0.45)
    once = core.segment(Z, FPS, pause=0.8)
    assert len(both.boundaries) == 2 and len(once.boundaries) == 1
    np.testing.assert_allclose(both.boundaries, [stop, start], atol=10)
    np.testing.assert_allclose(once.boundaries, truth, atol=3)
    for seg in (both, once):
        coarser = seg.at(merge_angle=170.0)
        assert set(coarser.boundaries.tolist()) <= set(seg.boundaries.tolist())


def test_the_pause_is_a_setting_of_the_detection_not_of_the_granularity() -> None:
    seg = core.segment(min_jerk_path([(0, 0, 0), (1, 0, 0), (1, 1, 0)], hold=24)[0], FPS)
    with pytest.raises(ValueError, match="only merge_angle, min_length and level"):
        seg.at(pause=0.8)
    with pytest.raises(ValueError, match="pause must lie between"):
        core.Settings(pause=-1.0)
