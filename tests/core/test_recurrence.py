"""The candidate engine read from the recurrence (dev/recurrence.py): what it reads that the shipped one does not."""

from __future__ import annotations

import numpy as np
from test_repetitions import TRIANGLE, cycles

from mocapseg import core
from mocapseg.core import features
from mocapseg.dev import bvh, recurrence
from testdata import DATA


def test_the_ten_forward_jumps_of_01_01_are_ten_repetitions_in_three_bouts():
    # counted by foot height: runs of 4, 3 and 3 jumps, with turns between (the shipped engine finds 8)
    take = bvh.read(DATA / "01_01.bvh")
    seg = core.segment(features.stack(take.bones())[1:], take.fps)
    _, bouts = recurrence.cuts(seg)
    assert [n for *_, n in bouts] == [4, 3, 3]


def test_a_repeated_cycle_is_one_bout_starting_where_the_body_leaves_its_rest():
    tempo = 1 + 0.15 * np.sin(np.arange(7))
    X, starts, end = cycles(TRIANGLE, 7, tempo=tempo)
    seg = core.segment(X, 60.0)
    found, bouts = recurrence.cuts(seg)
    assert len(bouts) == 1 and bouts[0][2] == 7
    assert np.abs(found - np.array([*starts, end])).max() <= 6
