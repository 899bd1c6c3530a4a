"""One settings object, and every level of detail from HCC's hierarchy: merge angle, minimum length, strengths."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mocapseg import core
from mocapseg.core import features, segment
from mocapseg.core.pipeline import shortest_first
from mocapseg.core.settings import Settings, angle, describe, threshold
from mocapseg.dev import bvh, oracle
from testdata import DATA


@pytest.fixture(scope="module")
def take():
    t = bvh.read(DATA / "131_03.bvh")
    return features.stack(t.bones()), t.fps


def test_defaults_are_the_papers_but_the_method_and_its_angle() -> None:
    s = Settings()
    assert (s.method, s.cutoff_hz, s.filter_order, s.variance, s.merge_angle, s.min_length) == (
        "hcc+", 3.0, 5, 0.8, None, 0.0
    )
    assert s.angle == 30.0
    paper = Settings(method="hcc")
    assert paper.angle == 90.0
    assert paper.threshold == 1.0  # exactly the paper's right angle, not 1 - cos(pi / 2) rounded
    assert s.replace(method="hcc") == paper  # no angle given: each method its own
    assert Settings(merge_angle=60.0).replace(method="hcc").angle == 60.0


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"method": "kmeans"}, "unknown method 'kmeans'"),
        ({"filter_order": 2.5}, "filter_order must be an integer"),
        ({"filter_order": 0}, "filter_order must lie between 1 and 12"),
        ({"cutoff_hz": math.nan}, "cutoff_hz must lie between"),
        ({"variance": "high"}, "variance must be a number"),
        ({"merge_angle": 181.0}, "merge_angle must lie between 0 and 180"),
        ({"min_length": -1.0}, "min_length must lie between"),
        ({"representation": "matrix"}, "unknown representation"),
        ({"cutoff_hz": True}, "cutoff_hz must be a number"),
    ],
)
def test_every_value_is_checked_when_settings_are_made(changes: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        Settings(**changes)
    with pytest.raises(ValueError, match=message):
        core.segment(np.zeros((20, 2)), 60.0, **changes)


def test_ranges_and_help_come_with_each_field() -> None:
    for name in core.settings.FIELDS:
        d = describe(name)
        assert d["label"] and d["help"]
        assert d["choices"] or d["default"] is None or d["low"] <= d["default"] <= d["high"]


def test_settings_and_keyword_overrides_are_the_same_thing(take) -> None:
    X, fps = take
    a = segment(X, fps, Settings(method="hcc+", cutoff_hz=4.0))
    b = segment(X, fps, method="hcc+", cutoff_hz=4.0)
    c = segment(X, fps, Settings(method="hcc+"), cutoff_hz=4.0)
    assert a.settings == b.settings == c.settings
    np.testing.assert_array_equal(a.boundaries, b.boundaries)
    np.testing.assert_array_equal(a.boundaries, c.boundaries)


@settings(max_examples=40, deadline=None)
@given(merge_angle=st.floats(0.0, 180.0))
def test_any_merge_angle_is_the_oracle_at_that_threshold(take, merge_angle: float) -> None:
    X, fps = take
    seg = segment(X[::3], fps / 3, method="hcc")
    at = seg.at(merge_angle=merge_angle)
    np.testing.assert_array_equal(at.boundaries, oracle.boundaries(seg.trajectory, threshold(merge_angle)))
    fresh = segment(X[::3], fps / 3, method="hcc", merge_angle=merge_angle)
    np.testing.assert_array_equal(at.boundaries, fresh.boundaries)


@pytest.mark.parametrize("method", ["hcc", "hcc+"])
def test_strengths_are_the_angle_above_which_each_boundary_disappears(take, method: str) -> None:
    X, fps = take
    seg = segment(X, fps, method=method, merge_angle=30.0)
    assert seg.strengths.shape == seg.boundaries.shape and np.all(seg.strengths > 30.0)
    step = 10 if method == "hcc" else 1
    for row, strength in zip(seg.boundaries[::step].tolist(), seg.strengths[::step].tolist()):
        assert row in seg.at(merge_angle=min(strength - 1e-6, 180.0)).boundaries
        if strength < 180.0:  # 180: an HCC+ rest, which no angle merges
            assert row not in seg.at(merge_angle=strength + 1e-6).boundaries
    # fewer cuts as the angle grows, each set inside the last
    previous = set(seg.boundaries.tolist())
    for a in (45.0, 90.0, 120.0, 170.0):
        rows = set(seg.at(merge_angle=a).boundaries.tolist())
        assert rows <= previous
        previous = rows
    assert angle(np.array([0.0, 1.0, 2.0])).tolist() == [0.0, 90.0, 180.0]


def test_min_length_removes_the_weaker_end_of_the_shortest_primitive_first() -> None:
    rows = np.array([10, 12, 30, 33, 60])
    strengths = np.array([100.0, 150.0, 120.0, 95.0, 170.0])
    keep = shortest_first(rows, strengths, frames=100, min_frames=5)
    # 10-12 (2 frames): 10 is weaker than 12 and goes; then 30-33 (3 frames): 33 is weaker than 30
    assert rows[keep].tolist() == [12, 30, 60]
    # the take's own first and last rows never go: a short first primitive loses its one inner end
    keep = shortest_first(np.array([2, 50]), np.array([179.0, 100.0]), frames=100, min_frames=5)
    assert keep.tolist() == [False, True]
    assert shortest_first(rows, strengths, 100, 0).all()


@pytest.mark.parametrize("method", core.METHODS)
def test_no_primitive_is_shorter_than_min_length_and_at_equals_a_fresh_run(take, method: str) -> None:
    X, fps = take
    seg = segment(X, fps, method=method)
    short = segment(X, fps, method=method, min_length=1.0)
    lengths = np.diff([0, *short.boundaries.tolist(), short.frames - 1]) / fps
    assert lengths.min() >= 1.0 and short.boundaries.size < seg.boundaries.size
    assert set(short.boundaries.tolist()) <= set(seg.boundaries.tolist())
    again = seg.at(min_length=1.0)
    np.testing.assert_array_equal(again.boundaries, short.boundaries)
    np.testing.assert_array_equal(again.strengths, short.strengths)
    assert again.settings == short.settings
    with pytest.raises(ValueError, match="only merge_angle, min_length and level"):
        seg.at(cutoff_hz=2.0)


def test_frames_and_rows_are_named_apart(take) -> None:
    X, fps = take
    seg = segment(X, fps)
    shifted = dataclasses.replace(seg, first_frame=1)
    assert shifted.segments == seg.segments
    assert shifted.segment_frames[0] == (1, seg.segments[0][1] + 1)
    np.testing.assert_array_equal(shifted.boundary_frames, seg.boundaries + 1)
