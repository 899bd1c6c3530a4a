"""Activities: a take is cut where one movement gives way to another, and the same movement is one kind."""

from __future__ import annotations

import numpy as np
import pytest

from mocapseg import core
from mocapseg.core import activities
from mocapseg.dev import amc

FPS = 60.0


def bout(columns: list[int], hz: float, seconds: float, width: int = 8, seed: int = 0, lean: int = 7) -> np.ndarray:
    """``seconds`` of a movement that swings ``columns`` (out of ``width``) at ``hz``, each a little out of phase,
    about a posture of its own (column ``lean`` turned by the movement's first column)."""
    rng = np.random.default_rng(seed)
    t = np.arange(round(seconds * FPS)) / FPS
    X = rng.normal(scale=1e-3, size=(len(t), width))
    X[:, lean] += 0.3 * columns[0]
    for i, c in enumerate(columns):
        X[:, c] += 0.6 * np.sin(2 * np.pi * hz * t + 0.7 * i)
    return X


def jacks(seconds: float, seed: int = 0) -> np.ndarray:
    return bout([0, 1, 2], 1.0, seconds, seed=seed)


def squats(seconds: float, seed: int = 0) -> np.ndarray:
    return bout([4, 5, 6], 0.4, seconds, seed=seed)


def test_a_take_of_two_movements_is_cut_where_one_gives_way_to_the_other_and_the_first_coming_back_is_its_kind():
    X = np.vstack([jacks(8), squats(10), jacks(8, seed=1)])
    seg = core.segment(X, FPS, level="activity")
    assert np.abs(seg.boundaries / FPS - [8, 18]).max() <= 1.0
    assert seg.kinds.tolist() == [0, 1, 0]


def test_one_movement_all_through_is_one_activity_however_slow_its_cycle():
    # a cycle of 2.5 s: every second-long window sees another part of it, yet the stretch is one activity
    seg = core.segment(bout([0, 1], 0.4, 20), FPS, level="activity")
    assert seg.boundaries.size == 0


def test_the_activity_level_does_not_move_with_the_granularity_and_comes_back_after_another_level():
    X = np.vstack([jacks(6), squats(8)])
    seg = core.segment(X, FPS, level="activity")
    coarse = seg.at(merge_angle=150.0)
    assert np.array_equal(coarse.boundaries, seg.boundaries)
    assert np.array_equal(seg.at(level="primitive").at(level="activity").boundaries, seg.boundaries)


def test_activities_are_cut_alike_at_60_and_at_120_fps():
    X = np.vstack([jacks(6), squats(8), jacks(6, seed=2)])
    doubled = np.repeat(X, 2, axis=0)
    slow, fast = core.segment(X, FPS, level="activity"), core.segment(doubled, 2 * FPS, level="activity")
    assert len(slow.boundaries) == len(fast.boundaries) == 2
    assert np.abs(slow.boundaries / FPS - fast.boundaries / (2 * FPS)).max() <= 0.25


def test_the_same_movement_in_two_takes_is_one_kind_of_activity_when_grouped():
    first = np.vstack([jacks(8), squats(10)])
    second = np.vstack([squats(9, seed=3), bout([2, 3], 0.7, 8, seed=4), jacks(8, seed=5)])
    segs = [core.segment(X, FPS) for X in (first, second)]
    found = core.group([(X, s) for X, s in zip((first, second), segs, strict=True)])
    a, b = core.grouping.grouped(segs, found, "activity")
    assert a.kinds.tolist() == [0, 1]
    assert b.kinds[0] == a.kinds[1] and b.kinds[2] == a.kinds[0]
    assert b.kinds[1] not in a.kinds


def test_energy_is_zero_for_one_distribution_and_near_one_for_two_far_apart():
    rng = np.random.default_rng(0)
    A, B = rng.normal(size=(300, 3)), rng.normal(size=(300, 3))
    assert activities.energy(A, B) < 0.02
    assert activities.energy(A, B + 100) > 0.95


@pytest.mark.parametrize("seconds", [0.5, 3.0])
def test_a_take_too_short_to_hold_two_activities_is_one(seconds):
    seg = core.segment(jacks(seconds), FPS, level="activity")
    assert seg.boundaries.size == 0 and seg.kinds.tolist() == [0]


def _exercises(name: str, up: int = 1, down: int = 1) -> tuple[amc.Take, core.Segmentation, np.ndarray]:
    """A warm-up of ``cmu_exercises`` at ``down / up`` times its tempo, segmented as the add-on reads a take
    (the root's rotation as its heading, its sides mirrored), and its label changes (rows)."""
    take = amc.at_tempo(amc.read(name), up, down) if up != down else amc.read(name)
    seg = core.segment(take.features(), take.fps, heading=range(4), mirror=take.mirror())
    return take, seg, np.flatnonzero(np.diff(take.labels)) + 1


def test_a_short_slow_bout_whose_halves_hold_less_than_two_cycles_each_is_one_activity_and_one_bout():
    # 13_31 a fifth slower: its first twist lasts 4.1 s, a turn to each side 1.9 s; one-second windows read its
    # halves as two activities, neither coming back by itself, and the bout was lost with the cut between them
    take, seg, truth = _exercises("13_31", 5, 4)
    cuts = seg.at(level="activity").boundaries
    assert not ((cuts > take.fps) & (cuts < truth[0] - take.fps)).any()
    assert np.abs(cuts - truth[0]).min() <= take.fps
    reps = seg.at(level="repetition")
    inside = np.zeros(seg.frames, dtype=bool)
    for (a, b), bout in zip(reps.segments, reps.bouts.tolist(), strict=True):
        inside[a:b] |= bout >= 0
    assert inside[: truth[0]].mean() > 0.9


def test_two_bouts_that_each_come_back_by_themselves_keep_the_cut_between_them_however_alike_they_move():
    # 13_29's toe touches (2.1 s a side) and knee raises (2.8 s) come back to themselves together too, at 1.4 s
    take, seg, truth = _exercises("13_29")
    cuts = seg.at(level="activity").boundaries
    assert len(cuts) == len(truth)
    assert np.abs(cuts - truth).max() <= take.fps


def test_the_kernel_band_read_a_block_of_rows_at_a_time_gives_the_cuts_of_one_row_at_a_time(monkeypatch):
    X = np.vstack([jacks(8), squats(10), jacks(8, seed=1), squats(12, seed=2)])
    W = activities.windows(X, FPS)
    blocks = activities.change_points(W)
    monkeypatch.setattr(activities, "KERNEL_ROWS", 1)
    assert np.array_equal(activities.change_points(W), blocks)
    assert len(blocks) == 3
