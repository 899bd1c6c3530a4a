"""Bouts read from a stretch's own recurrence (core.periods), its mirror left for right (core.mirror) included."""

from __future__ import annotations

import numpy as np
import pytest

from mocapseg import core
from mocapseg.core import mirror, periods, repetitions
from mocapseg.dev import amc

FPS = 60.0


def test_each_bone_s_mirror_is_found_by_its_name_in_each_naming_people_use():
    bones = ["Hips", "LHipJoint", "RHipJoint", "LeftUpLeg", "RightUpLeg", "lfemur", "rfemur", "hand.L", "hand.R",
             "thigh_l", "thigh_r", "lowerback", "Spine", "LThumb", "RThumb"]  # fmt: skip
    flip = mirror.flipped(bones)
    assert [flip[b] for b in bones] == ["Hips", "RHipJoint", "LHipJoint", "RightUpLeg", "LeftUpLeg", "rfemur",
                                         "lfemur", "hand.R", "hand.L", "thigh_r", "thigh_l", "lowerback", "Spine",
                                         "RThumb", "LThumb"]  # fmt: skip
    # a side token whose other side the skeleton lacks leaves the bone its own mirror
    assert mirror.flipped(["LeftArm", "Head"]) == {"LeftArm": "LeftArm", "Head": "Head"}


def test_a_mirrored_column_reads_the_other_side_with_blender_s_paste_flipped_signs():
    columns = [("Spine", c) for c in "wxyz"] + [(b, c) for b in ("LeftArm", "RightArm") for c in "wxyz"]
    columns += [("Hips", "location x"), ("Hips", "location y"), ("LeftLeg", "x"), ("LeftLeg", "y"), ("RightLeg", "x"),
                ("RightLeg", "y")]  # fmt: skip
    source, sign = mirror.of_columns(columns)
    assert source.tolist() == [0, 1, 2, 3, 8, 9, 10, 11, 4, 5, 6, 7, 12, 13, 16, 17, 14, 15]
    assert sign.tolist() == [1, 1, -1, -1] * 3 + [-1, 1] + [1, -1] * 2
    assert mirror.of_columns([("root", c) for c in "wxyz"] + [("spine", c) for c in "wxyz"]) is None


def _exercise(name: str, exercise: str) -> tuple[amc.Take, slice]:
    take = amc.read(name)
    rows = np.flatnonzero(take.labels == amc.EXERCISES.index(exercise))
    return take, slice(int(rows[0]), int(rows[-1]) + 1)


def test_the_mirror_rule_puts_a_symmetric_exercise_on_itself_and_a_twist_away_from_itself():
    """Jumping jacks are their own mirror; a twist to one side is not (it is the mirror of the next).  Read as
    the pipeline reads them: filtered, on the principal components of every column but the root's rotation,
    which turns with the heading (a body facing off the mirror's plane mirrors to another heading)."""
    take = amc.read("13_29")
    seg = core.segment(take.features(), take.fps, heading=range(4), mirror=take.mirror())
    far = {}
    for exercise in ("jumping jacks", "twist"):
        _, rows = _exercise("13_29", exercise)
        Y, M = seg.kinds_space[rows], seg.mirrored_space[rows]
        spread = np.sqrt(2 * np.mean(np.sum((Y - Y.mean(axis=0)) ** 2, axis=1)))
        far[exercise] = float(np.sqrt(np.mean(np.sum((M - Y) ** 2, axis=1)))) / spread
    assert far["jumping jacks"] < periods.RETURN < far["twist"], far
    # the mirror across another plane (x and y negated, not y and z) puts the jumping jacks far from themselves
    source, _ = take.mirror()
    other_plane = np.tile([1.0, -1.0, 1.0, -1.0], len(source) // 4)
    wrong = core.segment(take.features(), take.fps, heading=range(4), mirror=(source, other_plane))
    _, rows = _exercise("13_29", "jumping jacks")
    Y, M = wrong.kinds_space[rows], wrong.mirrored_space[rows]
    spread = np.sqrt(2 * np.mean(np.sum((Y - Y.mean(axis=0)) ** 2, axis=1)))
    assert float(np.sqrt(np.mean(np.sum((M - Y) ** 2, axis=1)))) / spread > periods.RETURN


def _sides(seconds: float, side_s: float) -> tuple[np.ndarray, tuple[np.ndarray, np.ndarray]]:
    """A left and a right limb raised in turn, each raise ``side_s`` long, as one column per side."""
    t = np.arange(round(seconds * FPS)) / FPS
    wave = np.sin(np.pi * t / side_s)
    left, right = np.maximum(wave, 0) ** 2, np.maximum(-wave, 0) ** 2
    X = np.column_stack([left, right, 0.3 * np.sin(2 * np.pi * t / 7.0)])
    return X, mirror.of_columns([("LeftLeg", "x"), ("RightLeg", "x"), ("Spine", "x")])


def test_a_stretch_whose_sides_take_turns_has_a_period_of_one_side_with_the_mirror_and_of_two_without():
    X, mirrored = _sides(6.0, 0.8)
    with_mirror = periods.period(X, FPS, mirror.apply(X, mirrored))
    without = periods.period(X, FPS)
    assert with_mirror is not None and with_mirror.mirrored
    assert with_mirror.rows == pytest.approx(0.8 * FPS, rel=0.1)
    assert without is not None and not without.mirrored
    assert without.rows == pytest.approx(1.6 * FPS, rel=0.1)


def test_motion_that_never_comes_back_has_no_period():
    walk = np.cumsum(np.random.default_rng(3).normal(size=(600, 3)), axis=0)
    assert periods.period(walk, FPS) is None


def test_a_twist_bout_is_found_with_the_mirror_one_repetition_a_side_and_is_missed_without_it():
    take, rows = _exercise("13_29", "twist")

    def inside(use_mirror: bool) -> tuple[float, int]:
        seg = core.segment(take.features(), take.fps, level="repetition", heading=range(4),
                           mirror=take.mirror() if use_mirror else None)  # fmt: skip
        covered = np.zeros(len(take.labels), dtype=bool)
        starts = 0
        for (a, b), bout, number in zip(seg.segments, seg.bouts.tolist(), seg.repetitions.tolist(), strict=True):
            covered[a:b] |= bout >= 0
            starts += int(number > 0 and rows.start <= a < rows.stop)
        return float(covered[rows].mean()), starts

    share, count = inside(True)
    side_s = (rows.stop - rows.start) / take.fps / count
    assert share >= 0.7 and count >= 3 and 1.2 <= side_s <= 2.2  # a twist to one side takes about 1.7 s
    assert inside(False)[0] < 0.1


def test_a_rest_after_a_bout_is_no_bout_however_regular_its_tremor():
    """The part of an activity a bout of kinds leaves, when it holds still (slower than HCC+'s rests), is not
    read for a period: a tremor of a thousandth of the movement comes back as regularly as any exercise."""
    t = np.arange(round(6.3 * FPS)) / FPS
    moving = np.column_stack([np.sin(2 * np.pi * t / 0.9), np.cos(2 * np.pi * t / 0.9)])
    tremor = 1e-3 * np.sin(2 * np.pi * np.arange(round(3 * FPS)) / (0.4 * FPS))
    Y = np.vstack([moving, moving[-1] + np.column_stack([tremor, tremor])])
    rows = np.array([*np.arange(0, 8) * round(0.9 * FPS), len(Y) - 1])  # a primitive a stroke, then the rest
    edges = np.full(len(rows), 30.0)
    edges[[0, -1]] = np.inf
    found = [[(i, i + 1) for i in range(7)]]  # the strokes' bout, from the take's start to the rest
    stretch = [(round(4.5 * FPS), len(Y) - 1)]  # an activity holding the bout's end and the rest
    assert repetitions._periodic(found, Y, None, rows, edges, stretch, FPS) == [[(int(rows[i]), int(rows[i + 1]))
                                                                              for i in range(7)]]  # fmt: skip
    assert periods.period(Y[rows[-2] :], FPS) is not None  # read for a period, the tremor would have one


def test_repetitions_cut_between_primitive_boundaries_have_strengths_and_every_primitive_its_bout():
    take, _ = _exercise("13_31", "arm circle")
    seg = core.segment(take.features(), take.fps, heading=range(4), mirror=take.mirror())
    reps, prims = seg.at(level="repetition"), seg.at(level="primitive")
    assert np.all((reps.strengths >= 0) & (reps.strengths <= 180))
    assert len(set(reps.boundaries.tolist()) - set(prims.boundaries.tolist())) > 0
    at = np.searchsorted(reps.boundaries, [a for a, _ in prims.segments], side="right")
    assert prims.bouts.tolist() == reps.bouts[at].tolist()
