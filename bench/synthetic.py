"""Semi-synthetic takes with known boundaries: real poses joined by minimum-jerk submovements.

A primitive is one submovement (Flash & Hogan 1985) from a key pose to the
next.  Key poses are real frames of every bundled take (``tests/data``, four
skeletons; quaternion features); each take draws its poses from one
skeleton.  Each :class:`Regime` varies one thing real takes vary:

- how a movement hands over to the next: a hold at rest (short, or 0.5 s
  and longer), or an overlap, the next starting before the previous ends;
- how far the direction turns there, from small turns to reversals;
- the frame rate (30, 60, 120 fps) and the sensor noise;
- per-dimension timing jitter, so joints do not start and stop together.

The truth follows how people label (bench/labels.py): the middle of each
overlap or short hold; both ends of a pause of ``PAUSE_S`` or more (the
pause is a primitive of its own: people mark where the body stops and where
it starts again, never inside).  Each take starts and ends at rest for
0.2-1.5 s; the first movement's start and the last one's end count when that
rest is ``PAUSE_S`` or more.  In most regimes a junction with an overlap
turns by at least 60 degrees; *any turn* has turns of every angle, and
there a slowing between two movements in nearly the same direction is a
boundary too.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

import numpy as np

from mocapseg.core import features
from mocapseg.dev import bvh

ROOT = Path(__file__).resolve().parents[1]
#: the bundled takes by skeleton; frame 0 of the MotionBuilder-style files is a reference pose, not motion
SKELETONS = {
    "3dsmax": ("131_01", "131_02", "131_03"),
    "motionbuilder": ("01_01", "12_01", "13_32"),
    "poser": ("10_01",),
    "golf": ("cmuGolf",),
}
REFERENCE_POSE_TAKES = SKELETONS["motionbuilder"]
#: a pause this long (seconds) or longer is a primitive of its own: marked at both ends, as people mark them
PAUSE_S = 0.3
#: no method may cut inside a hold this long (seconds) or longer, more than the tolerance from its ends
LONG_HOLD_S = 0.5
#: seeds whose takes choose constants and parameters, and the seeds that are scored; never the same
TUNE_SEEDS = (100, 101, 102, 103)
EVAL_SEEDS = (0, 1, 2, 3, 4)


@dataclass(frozen=True)
class Regime:
    name: str
    description: str
    fps: float = 60.0
    noise: float = 0.002  #: Gaussian sensor noise on the quaternion features (sigma)
    hold: tuple[float, float] = (0.0, 0.0)  #: seconds of rest between movements (uniform range)
    overlap: tuple[float, float] = (0.0, 0.0)  #: share of a movement's duration the next starts early
    turn: tuple[float, float] = (0.0, 180.0)  #: degrees between consecutive movements in pose space
    jitter_s: float = 0.0  #: per-dimension timing jitter (seconds, uniform +-)
    duration: tuple[float, float] = field(default=(0.5, 1.2))  #: seconds per movement
    #: the share of junctions that stop (a hold, no overlap); the others overlap without a hold.  None: every
    #: junction draws both, and the hold less the overlap is what it gets
    stop_share: float | None = None


_STOPS = {"hold": (0.1, 0.4)}
_COARTICULATED = {"overlap": (0.1, 0.3), "turn": (60.0, 180.0), "jitter_s": 0.05}
REGIMES: tuple[Regime, ...] = (
    Regime("stops", "short holds (0.1-0.4 s), any turn", **_STOPS),
    Regime("pauses", "pauses of 0.1-1.5 s, any turn: both ends of those of 0.3 s or more", hold=(0.1, 1.5)),
    Regime("long holds", "holds of 0.5-2 s, any turn: cut where the body stops and starts", hold=(0.5, 2.0)),
    Regime("small turns", "short holds, turns of 0-45 degrees", hold=(0.1, 0.4), turn=(0.0, 45.0)),
    Regime("co-articulated", "10-30 % overlap, turns of 60-180 degrees, joints jittered", **_COARTICULATED),
    Regime("deep overlap", "30-45 % overlap, turns of 90-180 degrees, joints jittered", overlap=(0.3, 0.45),
           turn=(90.0, 180.0), jitter_s=0.05),
    Regime("reversals", "10-30 % overlap, turns of 150-180 degrees", overlap=(0.1, 0.3), turn=(150.0, 180.0)),
    Regime("30 fps", "stops and overlaps mixed, at 30 fps", fps=30.0, hold=(0.0, 0.3), **_COARTICULATED),
    Regime("120 fps", "stops and overlaps mixed, at 120 fps", fps=120.0, hold=(0.0, 0.3), **_COARTICULATED),
    Regime("noisy", "stops and overlaps mixed, noise x5", noise=0.01, hold=(0.0, 0.3), **_COARTICULATED),
    Regime("any turn", "10-30 % overlap, turns of 0-180 degrees, a fifth of junctions a 0.1-0.4 s stop",
           overlap=(0.1, 0.3), turn=(0.0, 180.0), jitter_s=0.05, hold=(0.1, 0.4), stop_share=0.2),
)
BY_NAME = {r.name: r for r in REGIMES}


@dataclass(frozen=True)
class Synthetic:
    features: np.ndarray
    fps: float
    truth: np.ndarray  #: boundary frames
    holds: np.ndarray  #: (first, last) frame of every hold of LONG_HOLD_S or more
    turns: np.ndarray  #: degrees turned at each junction
    regime: str
    seed: int
    skeleton: str


@cache
def pose_pool(skeleton: str) -> np.ndarray:
    """Real poses (quaternion features), every 10th frame of the bundled takes of one skeleton."""
    poses = []
    for name in SKELETONS[skeleton]:
        q = features.stack(bvh.read(ROOT / "tests" / "data" / f"{name}.bvh").bones())
        poses.append(q[1::10] if name in REFERENCE_POSE_TAKES else q[::10])
    return np.concatenate(poses)


@cache
def _typical_step_cached(skeleton: str) -> float:
    pool = pose_pool(skeleton)
    rng = np.random.default_rng(0)
    pairs = rng.integers(len(pool), size=(2000, 2))
    return float(np.median(np.linalg.norm(pool[pairs[:, 0]] - pool[pairs[:, 1]], axis=1)))


def _typical_step(pool: np.ndarray) -> float:
    """The median distance between two poses of ``pool``."""
    return next(_typical_step_cached(k) for k in SKELETONS if pose_pool(k) is pool)


def min_jerk(tau: np.ndarray) -> np.ndarray:
    tau = np.clip(tau, 0.0, 1.0)
    return tau**3 * (10 - 15 * tau + 6 * tau**2)


def _angles(previous: np.ndarray, steps: np.ndarray) -> np.ndarray:
    with np.errstate(invalid="ignore", divide="ignore"):
        cos = steps @ previous / (np.linalg.norm(steps, axis=1) * np.linalg.norm(previous))
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def _next_pose(rng, pool, current, previous_step, turn) -> tuple[np.ndarray, float]:
    """A pool pose a typical step away whose step turns by an angle drawn from ``turn``, and that angle.

    In many dimensions random steps are nearly orthogonal, so when no pool
    pose turns within 10 degrees of the drawn angle, the nearest one's step is
    turned to it in the plane it spans with the previous step, at the pool's
    typical step length (so a run of small turns cannot grow without bound).
    """
    candidates = pool[rng.integers(len(pool), size=400)]
    steps = candidates - current
    size = np.linalg.norm(steps, axis=1)
    ok = size > np.median(size) * 0.5
    if previous_step is None:
        return candidates[np.flatnonzero(ok)[0]], float("nan")
    angles = np.where(ok, _angles(previous_step, steps), np.nan)
    target = rng.uniform(*turn)
    i = int(np.nanargmin(np.abs(angles - target)))
    if abs(angles[i] - target) > 10.0:
        # bend the step towards the target angle within the plane of the previous step and this one
        u = previous_step / np.linalg.norm(previous_step)
        w = steps[i] - (steps[i] @ u) * u
        w /= np.linalg.norm(w)
        a = np.radians(target)
        candidates[i] = current + _typical_step(pool) * (np.cos(a) * u + np.sin(a) * w)
        angles[i] = target
    return candidates[i], float(angles[i])


def generate(regime: Regime | str, seed: int, *, frames_at_60: int = 6000) -> Synthetic:
    """One take of about ``frames_at_60`` / 60 seconds, at the regime's frame rate."""
    regime = BY_NAME[regime] if isinstance(regime, str) else regime
    rng = np.random.default_rng(seed)
    skeleton = list(SKELETONS)[seed % len(SKELETONS)]
    pool = pose_pool(skeleton)
    fps = regime.fps
    first = pose = pool[rng.integers(len(pool))]
    starts, durations, steps, truth, holds, turns = [], [], [], [], [], []
    lead = rng.uniform(0.2, 1.5) * fps  # the take starts and ends at rest
    t, step = lead, None  # frames
    if lead >= PAUSE_S * fps:
        truth.append(lead)
    if lead >= LONG_HOLD_S * fps:
        holds.append((0.0, lead))
    end = frames_at_60 / 60.0 * fps
    while t < end - 1.5 * fps:
        target, turned = _next_pose(rng, pool, pose, step, regime.turn)
        if step is not None:
            turns.append(turned)
        step = target - pose
        duration = rng.uniform(*regime.duration) * fps
        starts.append(t)
        durations.append(duration)
        steps.append(step)
        pose = target
        hold = rng.uniform(*regime.hold) * fps
        overlap = rng.uniform(*regime.overlap) * duration
        if regime.stop_share is not None:
            if rng.uniform() < regime.stop_share:
                overlap = 0.0
            else:
                hold = 0.0
        if hold >= LONG_HOLD_S * fps:
            holds.append((t + duration, t + duration + hold))
        if hold >= PAUSE_S * fps:
            truth += [t + duration, t + duration + hold]
        else:
            truth.append(t + duration + (hold - overlap) / 2)
        t += duration + hold - overlap
    last = max(s + d for s, d in zip(starts, durations, strict=True))
    tail = rng.uniform(0.2, 1.5) * fps
    # the last movement's end is a boundary only when a long rest follows it
    truth = [b for b in truth if b < last - 1] + ([last] if tail >= PAUSE_S * fps else [])
    n = int(np.ceil(last + tail))
    if tail >= LONG_HOLD_S * fps:
        holds.append((last, n - 1.0))
    dims = len(first)
    X = np.zeros((n, dims))
    done = np.zeros((n + 1, dims))  # each movement's whole step from the frame after its window on
    jitter = regime.jitter_s * fps
    for start, duration, d in zip(starts, durations, steps, strict=True):
        shift = rng.uniform(-jitter, jitter, size=dims) if jitter else 0.0
        lo, hi = max(0, int(start - jitter)), min(n, int(np.ceil(start + duration + jitter)) + 1)
        time = np.arange(lo, hi, dtype=np.float64)[:, None]
        X[lo:hi] += d * min_jerk((time - start - shift) / duration)
        done[hi] += d
    X += first + np.cumsum(done[:n], axis=0)
    X += rng.normal(scale=regime.noise, size=X.shape)
    return Synthetic(
        X, fps, np.round(truth).astype(np.int64), np.round(np.array(holds).reshape(-1, 2)).astype(np.int64),
        np.array(turns[: len(truth)]), regime.name, seed, skeleton,
    )  # fmt: skip


def inside_holds(found: np.ndarray, take: Synthetic, margin: float) -> int:
    """How many of ``found`` lie inside a long hold, more than ``margin`` frames from both its ends."""
    return int(sum(((found > a + margin) & (found < b - margin)).sum() for a, b in take.holds))
