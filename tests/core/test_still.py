"""A take that holds still has no boundaries, whatever the frame rate and the method: noise is not motion."""

from __future__ import annotations

import numpy as np
import pytest

from mocapseg import core

RATES = (24.0, 25.0, 30.0, 60.0, 120.0)
#: a T-pose of 30 quaternion bones
POSE = np.tile([1.0, 0.0, 0.0, 0.0], (1, 30))


@pytest.mark.parametrize("fps", RATES)
@pytest.mark.parametrize("method", core.METHODS)
@pytest.mark.parametrize("jitter", [0.0, 1e-7, 1e-3])
def test_a_motionless_or_noise_only_take_has_no_cuts(fps: float, method: str, jitter: float) -> None:
    """Jitter in radians per channel (1e-3: 0.06 degrees); at 24 and 25 fps the filter's rounding alone cut
    a motionless take every few frames."""
    rng = np.random.default_rng(int(fps))
    X = np.repeat(POSE, int(25 * fps), axis=0) + rng.normal(0.0, jitter, (int(25 * fps), POSE.shape[1]))
    seg = core.segment(X, fps, method=method)
    assert seg.boundaries.size == 0
    assert seg.at(merge_angle=1.0).boundaries.size == 0


@pytest.mark.parametrize("fps", RATES)
def test_a_still_take_with_one_gesture_is_cut_where_the_gesture_starts_and_ends(fps: float) -> None:
    """The noise around one second of movement in 20 s of holding still is not cut."""
    rng = np.random.default_rng(1)
    n = int(20 * fps)
    t = np.arange(n) / fps
    X = np.repeat(POSE, n, axis=0) + rng.normal(0.0, 1e-3, (n, POSE.shape[1]))
    tau = np.clip(t - 9.0, 0.0, 1.0)
    X[:, [1, 6]] += np.outer(10 * tau**3 - 15 * tau**4 + 6 * tau**5, [0.3, 0.2])
    seconds = core.segment(X, fps).boundary_frames / fps
    assert seconds.size == 2
    assert 9.0 <= seconds[0] < 9.25 and 9.75 < seconds[1] <= 10.0
