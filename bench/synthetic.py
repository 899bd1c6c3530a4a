"""Semi-synthetic takes with known boundaries: real CMU poses joined by minimum-jerk submovements.

A primitive is one submovement (Flash & Hogan 1985) from a key pose to the
next; key poses are real frames of the bundled CMU takes (31-joint skeleton,
quaternion features).  Three regimes:

- ``stops``: every submovement ends at rest, holds briefly, then the next starts;
  consecutive submovements turn by more than 90 degrees in pose space.
- ``co-articulated``: the next submovement starts before the previous ends
  (20-50 % overlap) and each dimension's timing is jittered by a few frames, so
  whole-body speed dips but rarely reaches zero; turns above 90 degrees.
- ``any-turn``: as co-articulated, with turns of any angle from 0 to 180 degrees.

The truth is the middle of each hold or overlap.  Sensor noise is added on top.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
from scipy import signal

from mocapseg import core
from mocapseg.core import features
from mocapseg.dev import bvh

ROOT = Path(__file__).resolve().parents[1]
REGIMES = ("stops", "co-articulated", "any-turn")
FPS = 60.0
#: one skeleton family (MotionBuilder-style naming); frame 0 of these files is a reference pose, not motion
REFERENCE_POSE_TAKES = ("01_01", "12_01", "13_32")


@dataclass(frozen=True)
class Synthetic:
    features: np.ndarray
    fps: float
    truth: np.ndarray  # boundary frames
    regime: str
    seed: int


@lru_cache(maxsize=1)
def pose_pool() -> np.ndarray:
    """Real poses (quaternion features), every 10th frame of the bundled 31-joint takes of one skeleton family."""
    poses = []
    for name in REFERENCE_POSE_TAKES:  # one skeleton, so poses are comparable
        take = bvh.read(ROOT / "tests" / "data" / f"{name}.bvh")
        q = features.stack(take.bones())
        poses.append(q[1::10])  # frame 0 is a synthetic reference pose in these files
    return np.concatenate(poses)


def min_jerk(tau: np.ndarray) -> np.ndarray:
    tau = np.clip(tau, 0.0, 1.0)
    return tau**3 * (10 - 15 * tau + 6 * tau**2)


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.degrees(np.arccos(np.clip(a @ b / (np.linalg.norm(a) * np.linalg.norm(b)), -1, 1))))


def _next_pose(rng, pool, current, previous_step, regime) -> np.ndarray:
    """A pool pose far enough away whose step turns as the regime requires."""
    candidates = pool[rng.integers(len(pool), size=300)]
    steps = candidates - current
    size = np.linalg.norm(steps, axis=1)
    ok = size > np.median(size) * 0.5
    if previous_step is None:
        return candidates[np.flatnonzero(ok)[0]]
    angles = np.array([_angle(previous_step, s) if g else np.nan for s, g in zip(steps, ok, strict=True)])
    if regime == "any-turn":
        target = rng.uniform(0, 180)
        return candidates[int(np.nanargmin(np.abs(angles - target)))]
    good = np.flatnonzero(angles > 95)  # a margin above 90 degrees
    return candidates[good[0]] if len(good) else candidates[int(np.nanargmax(angles))]


def generate(
    regime: str, seed: int, *, frames: int = 6000, noise: float = 0.002, jitter_frames: float = 4.0
) -> Synthetic:
    """One take of at least ``frames`` frames at 60 fps."""
    if regime not in REGIMES:
        raise ValueError(f"unknown regime {regime!r}")
    rng = np.random.default_rng(seed)
    pool = pose_pool()
    first = pose = pool[rng.integers(len(pool))]
    starts, durations, steps, truth = [], [], [], []
    t, step = 0.5 * FPS, None  # frames; a short rest first
    while t < frames - 1.5 * FPS:
        target = _next_pose(rng, pool, pose, step, regime)
        step = target - pose
        duration = rng.uniform(0.5, 1.2) * FPS
        starts.append(t)
        durations.append(duration)
        steps.append(step)
        pose = target
        if regime == "stops":
            hold = rng.uniform(0.1, 0.4) * FPS
            truth.append(t + duration + hold / 2)
            t += duration + hold
        else:
            overlap = rng.uniform(0.2, 0.5) * duration
            truth.append(t + duration - overlap / 2)
            t += duration - overlap
    truth = truth[:-1]  # the last submovement's end is the take's end, not a boundary
    n = int(np.ceil(max(s + d for s, d in zip(starts, durations, strict=True)) + 0.5 * FPS))
    time = np.arange(n, dtype=np.float64)[:, None]
    X = np.repeat(first[None, :], n, axis=0)
    dims = X.shape[1]
    for start, duration, d in zip(starts, durations, steps, strict=True):
        shift = rng.uniform(-jitter_frames, jitter_frames, size=dims) if regime != "stops" else np.zeros(dims)
        X += d * min_jerk((time - start - shift) / duration)
    X += rng.normal(scale=noise, size=X.shape)
    return Synthetic(X, FPS, np.round(truth).astype(np.int64), regime, seed)


def speed_minimum_ratio(X: np.ndarray, fps: float) -> float:
    """Median of the speed's local minima over its mean speed, in the reduced (PCA) space the methods see.

    Minima count when their prominence is at least 5 % of the mean speed;
    the first and last half second are left out.
    """
    Z = core.segment(X, fps).trajectory
    speed = np.linalg.norm(np.gradient(Z, axis=0), axis=1)
    edge = int(0.5 * fps)
    inner = speed[edge:-edge]
    minima, _ = signal.find_peaks(-inner, prominence=0.05 * inner.mean())
    return float(np.median(inner[minima]) / speed.mean()) if len(minima) else float("nan")
