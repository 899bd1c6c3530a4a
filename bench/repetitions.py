"""The repetition level against repeated work with a known truth, a real task, walks and jumps; kinds against people.

    .venvs/dev/bin/python bench/repetitions.py        # prints the tables (part of make bench)

Four benchmarks:

- **Semi-synthetic repeated work** (:func:`generate`): real poses of every
  skeleton in ``tests/data`` (quaternion features), joined into cycles of
  1-4 minimum-jerk movements repeated 3-30 times, the tempo drifting by up
  to +-20 % over a bout and the amplitude by +-10 % per repetition,
  neighbouring movements overlapping by up to 30 %; bouts separated by
  pauses or by a direct change of pattern, with non-repeated movements
  between them, sensor noise, at 30, 60 and 120 fps.  A one-movement cycle
  is a closed loop traced from rest to rest; in the *varying* regime each
  repetition is a reach, one to three strokes there and back across it,
  and the return, so no pattern of kinds repeats exactly; in *stirring*, turns of a
  circle at an even speed, with no rest or slowing between them; in
  *swaying* (built after every constant was chosen, :data:`LATER`) the
  posture drifts under each bout.  The truth: each repetition's
  start and the last one's end, and both ends of every non-repeated
  movement (they lie between pauses).  Scored by one-to-one F1 at 1/3 s and
  at a quarter of the take's median repetition (at least 0.1 s, at most
  1/3 s), strictly, and phase-free: each bout's cuts may move by one
  constant offset of up to half a repetition (which point of a cycle starts
  it is a convention).  "Count exact": the share of bouts whose number of
  repetitions is found exactly; "one bout": the share whose repetitions are
  found as one bout, numbered on rather than starting again.
- **A real task repeated** (:func:`task_table`): one person's pick-and-place
  recordings end to end, each a repetition of the task.
- **Gait cycles of real walks** (:func:`gait`): the truth is where the same
  foot comes down (forward kinematics of the BVH, the foot's height minima
  while it is slow), which the method never sees, and where each stride is cut
  (:func:`stride_table`: at a foot's contact, read from any frame on); and **real jumps**
  (:func:`jumps`): where both feet come down together.
- **Kinds against people** (:func:`kinds_table`): the adjusted Rand index
  between :func:`core.group`'s kinds and the labels' names on the
  pick-and-place recordings (bench/labels.py), for the people's own
  segments, pooled over one person's takes and over both, beside k-means on
  each segment's start pose, end pose and direction given the true number
  of kinds.

Baselines are scored the same way: every primitive-level method's cuts read
as repetition cuts, and a periodicity baseline (the period from the
autocorrelation of the reduced trajectory, cuts one period apart at its
slowest phase).
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from types import ModuleType

import labels
import numpy as np
import synthetic
from scipy import signal
from scipy.cluster.vq import kmeans2

from mocapseg import core
from mocapseg.core import baselines
from mocapseg.dev import evaluate, recurrence

#: seeds whose takes choose constants, and the seeds that are scored; never the same
TUNE_SEEDS = tuple(range(100, 106))
EVAL_SEEDS = tuple(range(6))
CHANCE_DRAWS = 20
PAUSE = (0.3, 1.5)  #: seconds of rest around non-repeated movements and between bouts


@dataclass(frozen=True)
class Regime:
    name: str
    description: str
    movements: tuple[int, int] = (1, 4)  #: movements per cycle (inclusive)
    duration: tuple[float, float] = (0.35, 0.9)  #: seconds per movement
    fps: float = 60.0
    noise: float = 0.002
    #: a cycle of a reach, 1-3 strokes there and back, and the return: repetitions hold 4-8 movements
    varying: bool = False
    #: turns of a circle at an even speed (stirring), each 0.5-1.5 s: no rest or slowing between them
    stirring: bool = False
    #: degrees each movement of a cycle turns from the one before
    turn: tuple[float, float] = (60.0, 180.0)
    #: over each bout the posture drifts by up to this many typical movements (leaning in, shifting weight)
    sway: float = 0.0


REGIMES = (
    Regime("mixed", "cycles of 1-4 movements"),
    Regime("strokes", "two-movement cycles (down and back)", movements=(2, 2)),
    Regime("loops", "one-movement cycles (a closed loop from rest to rest)", movements=(1, 1)),
    Regime("long cycles", "cycles of 3-4 movements", movements=(3, 4)),
    Regime("fast", "movements of 0.15-0.3 s (about 2-3 beats per second)", duration=(0.15, 0.3)),
    Regime("30 fps", "cycles of 1-4 movements at 30 fps", fps=30.0),
    Regime("120 fps", "cycles of 1-4 movements at 120 fps", fps=120.0),
    Regime("noisy", "cycles of 1-4 movements, noise x5", noise=0.01),
    # the strokes go across the reach (sawing, salting): one that turned back along it would retrace the reach
    # and the return, a there-and-back that people cut at every stroke, not where this truth puts the cut
    Regime("varying", "a reach, 1-3 strokes there and back across it, the return: 4-8 movements a repetition",
           varying=True, turn=(60.0, 135.0)),
    Regime("stirring", "turns of a circle at an even speed, 0.5-1.5 s each, no slowing between them", stirring=True),
)
#: regimes built after every constant was chosen: scored on the evaluation seeds, never used to choose one
LATER = (
    Regime("swaying", "cycles of 1-4 movements while the posture drifts by up to one movement over each bout",
           sway=1.0),
)
BY_NAME = {r.name: r for r in (*REGIMES, *LATER)}


@dataclass(frozen=True)
class Bout:
    start: float  #: frame where the first repetition starts
    end: float  #: frame where the last one ends
    count: int
    period: float  #: mean frames per repetition


@dataclass(frozen=True)
class RepeatedTake:
    features: np.ndarray
    fps: float
    truth: np.ndarray  #: repetition starts, bout ends, both ends of non-repeated movements (frames)
    bouts: tuple[Bout, ...]
    skeleton: str


class _Moves:
    """Minimum-jerk movements summed into one trajectory: each a step plus two bulges that vanish at its ends."""

    def __init__(self) -> None:
        self.items: list[tuple[float, float, np.ndarray, np.ndarray, np.ndarray]] = []
        self.turns: list[tuple[float, float, np.ndarray, np.ndarray]] = []

    def turn(self, start: float, duration: float, u: np.ndarray, v: np.ndarray) -> None:
        """One turn of a circle at an even speed, from the pose it starts at back to it."""
        self.turns.append((start, duration, u, v))

    def add(self, start: float, duration: float, step: np.ndarray, bulge: np.ndarray, loop: np.ndarray) -> None:
        self.items.append((start, duration, step, bulge, loop))

    def trajectory(self, first: np.ndarray, n: int) -> np.ndarray:
        X = np.tile(first, (n, 1))
        for start, duration, step, bulge, loop in self.items:
            t = np.arange(n, dtype=np.float64)[:, None]
            m = synthetic.min_jerk((t - start) / duration)
            X += step * m + bulge * np.sin(np.pi * m) + loop * np.sin(2 * np.pi * m)
        for start, duration, u, v in self.turns:
            t = np.arange(n, dtype=np.float64)[:, None]
            phase = 2 * np.pi * np.clip((t - start) / duration, 0.0, 1.0)
            X += u * (np.cos(phase) - 1) + v * np.sin(phase)
        return X


def _cycle_poses(rng: np.random.Generator, pool: np.ndarray, start: np.ndarray, m: int,
                 turn: tuple[float, float]) -> list[np.ndarray]:  # fmt: skip
    poses, step = [start], None
    for _ in range(m - 1):
        nxt, _ = synthetic._next_pose(rng, pool, poses[-1], step, turn)
        step = nxt - poses[-1]
        poses.append(nxt)
    return poses


def _perpendicular(rng: np.random.Generator, step: np.ndarray, size: float) -> np.ndarray:
    r = rng.normal(size=step.shape)
    if np.linalg.norm(step) > 0:
        u = step / np.linalg.norm(step)
        r -= (r @ u) * u
    return size * r / np.linalg.norm(r)


def generate(regime: Regime | str, seed: int, *, seconds: float = 100.0) -> RepeatedTake:
    """One take of about ``seconds`` of repeated work (see the module's docstring)."""
    regime = BY_NAME[regime] if isinstance(regime, str) else regime
    rng = np.random.default_rng(seed)
    skeleton = list(synthetic.SKELETONS)[seed % len(synthetic.SKELETONS)]
    pool = synthetic.pose_pool(skeleton)
    typical = synthetic._typical_step(pool)
    fps = regime.fps
    moves = _Moves()
    first = pose = pool[rng.integers(len(pool))]
    t = rng.uniform(*PAUSE) * fps
    truth: list[float] = []
    bouts: list[Bout] = []
    end = seconds * fps
    direct = False  # the previous bout ended without a pause
    while t < end:
        if rng.uniform() < 0.3 and not direct:  # one to three movements that do not repeat, between pauses
            for _ in range(int(rng.integers(1, 4))):
                target, _ = synthetic._next_pose(rng, pool, pose, None, (0.0, 180.0))
                d = rng.uniform(0.5, 1.2) * fps
                moves.add(t, d, target - pose, _perpendicular(rng, target - pose, 0.2 * typical), 0 * pose)
                truth += [t, t + d]
                pose = target
                t += d + rng.uniform(*PAUSE) * fps
            continue
        if regime.stirring:
            count = int(rng.integers(3, 31))
            u = _perpendicular(rng, 0 * pose, 0.5 * typical)
            v = _perpendicular(rng, u, 0.5 * typical)
            base, phase, rate, start = rng.uniform(0.5, 1.5) * fps, rng.uniform(0, 2 * np.pi), rng.uniform(0.5, 2.0), t
            for k in range(count):
                amp = 1.0 + rng.uniform(-0.1, 0.1)
                d = base * (1.0 + 0.2 * np.sin(phase + rate * 2 * np.pi * k / count))
                truth.append(t)
                moves.turn(t, d, amp * u, amp * v)
                t += d
            bouts.append(Bout(start, t, count, (t - start) / count))
            truth.append(t)
            direct = False
            t += rng.uniform(*PAUSE) * fps
            continue
        m = 3 if regime.varying else int(rng.integers(regime.movements[0], regime.movements[1] + 1))
        count = int(rng.integers(3, 31))
        keys = _cycle_poses(rng, pool, pose, m, regime.turn)
        # legs: (from key, to key); a varying cycle reaches 0 -> 1, strokes 1 -> 2 -> 1, returns 1 -> 0
        legs = [(0, 1), (1, 2), (2, 1), (1, 0)] if regime.varying else [(j, (j + 1) % m) for j in range(m)]
        base = rng.uniform(*regime.duration, size=len(legs)) * fps
        overlap = rng.uniform(0.0, 0.3)
        bulges = [_perpendicular(rng, keys[b] - keys[a], 0.15 * typical) for a, b in legs]
        loop = _perpendicular(rng, bulges[0], 0.3 * typical) if m == 1 else 0 * pose
        if m == 1:
            bulges[0] = _perpendicular(rng, loop, 0.5 * typical)
        phase, rate = rng.uniform(0, 2 * np.pi), rng.uniform(0.5, 2.0)
        start, junction = t, 0.0
        for k in range(count):
            tempo = 1.0 + 0.2 * np.sin(phase + rate * 2 * np.pi * k / count)
            amp = 1.0 + rng.uniform(-0.1, 0.1)
            truth.append(t + junction)  # the middle of the overlap with the previous repetition
            order = range(len(legs))
            if regime.varying:
                order = [0, *[1, 2] * int(rng.integers(1, 4)), 3]
            for j in order:
                a, b = keys[legs[j][0]], keys[legs[j][1]]
                d = base[j] * tempo
                moves.add(t, d, amp * (b - a) if m > 1 else 0 * pose, amp * bulges[j], amp * loop)
                last_end = t + d
                junction = d * overlap / 2
                t += d * (1.0 - overlap)
        bouts.append(Bout(start, last_end, count, (last_end - start) / count))
        truth.append(last_end)
        if regime.sway:  # the whole bout drifts, smoothly, from its first repetition to its last
            drift = _perpendicular(rng, 0 * pose, rng.uniform(0.0, regime.sway) * typical)
            moves.add(start, last_end - start, drift, 0 * pose, 0 * pose)
            pose = pose + drift
        # the amplitude changes leave the pose where the cycle started; the next movement starts from there
        direct = rng.uniform() < 0.4
        t = last_end + (0.0 if direct else rng.uniform(*PAUSE) * fps)
    n = int(np.ceil(t + rng.uniform(*PAUSE) * fps))
    X = moves.trajectory(first, n) + rng.normal(scale=regime.noise, size=(n, len(first)))
    truth_rows = np.unique(np.round(truth).astype(np.int64))
    return RepeatedTake(X, fps, truth_rows[(truth_rows > 0) & (truth_rows < n - 1)], tuple(bouts), skeleton)


def tolerance(take: RepeatedTake) -> float:
    """A quarter of the take's median repetition, at least 0.1 s and at most 1/3 s, in frames."""
    period = float(np.median([b.period for b in take.bouts])) if take.bouts else take.fps
    return quarter(period, take.fps)


def quarter(period: float, fps: float) -> float:
    """A quarter of ``period`` (frames), at least 0.1 s and at most 1/3 s."""
    return float(np.clip(period / 4, 0.1 * fps, fps / 3))


def phase_free(found: np.ndarray, take: RepeatedTake, tol: float) -> np.ndarray:
    """``found`` with the cuts inside each bout moved by the one offset (up to half a repetition) that
    matches most of that bout's truth."""
    out = np.asarray(found, dtype=float).copy()
    for b in take.bouts:
        inside = (out > b.start + tol) & (out < b.end - tol)
        if not inside.any():
            continue
        ref = take.truth[(take.truth > b.start + tol) & (take.truth < b.end - tol)]
        best, shift = -1, 0.0
        for offset in np.arange(-b.period / 2, b.period / 2 + 1):
            hit = evaluate.match(out[inside] + offset, ref, tol).matched
            if hit > best:
                best, shift = hit, offset
        out[inside] += shift
    return out


def found_in(seg: core.Segmentation, take: RepeatedTake) -> list[list[int]]:
    """Per truth bout: the bout found of each repetition found inside it (by its middle)."""
    found = [((a + b) / 2, bout) for (a, b), n, bout in zip(seg.segments, seg.repetitions, seg.bouts, strict=True) if n]
    return [[bout for m, bout in found if b.start < m < b.end] for b in take.bouts]


def counts_exact(seg: core.Segmentation, take: RepeatedTake) -> list[bool]:
    """Per truth bout: whether the repetitions found inside it are as many."""
    return [len(inside) == b.count for inside, b in zip(found_in(seg, take), take.bouts, strict=True)]


def one_bout(seg: core.Segmentation, take: RepeatedTake) -> list[bool]:
    """Per truth bout: whether the repetitions found inside it are all of one bout found, numbered on from one
    to the last rather than starting again."""
    return [len(set(inside)) == 1 for inside in found_in(seg, take)]


def periodic_cuts(Z: np.ndarray, fps: float) -> np.ndarray:
    """The periodicity baseline: the period is the highest autocorrelation peak of the centred reduced
    trajectory between 0.2 and 5 s; cuts fall one period apart at the phase where the speed is lowest on
    average, each moved to the slowest row within a quarter period."""
    Y = Z - Z.mean(axis=0)
    n = len(Y)
    spectrum = np.fft.rfft(Y, 2 * n, axis=0)
    ac = np.fft.irfft((spectrum * spectrum.conj()).real.sum(axis=1))[:n]
    lo, hi = int(0.2 * fps), min(int(5 * fps), n // 2)
    if hi <= lo + 2:
        return np.empty(0, dtype=np.int64)
    peaks, _ = signal.find_peaks(ac[lo:hi])
    if peaks.size == 0:
        return np.empty(0, dtype=np.int64)
    period = lo + int(peaks[np.argmax(ac[lo:hi][peaks])])
    s = baselines.speed(Z)
    phase = int(np.argmin([s[p::period].mean() for p in range(period)]))
    cuts, w = [], max(1, period // 4)
    for c in range(phase, n, period):
        a, b = max(0, c - w), min(n, c + w + 1)
        cuts.append(a + int(np.argmin(s[a:b])))
    return np.unique(np.array(cuts, dtype=np.int64))


METHODS = ("hcc+ repetitions", "hcc+", "hcc", "velocity", "curvature", "periodicity")


def cuts(method: str, X: np.ndarray, fps: float, heading: Sequence[int] | None = None,
         mirror: tuple[np.ndarray, np.ndarray] | None = None) -> tuple[np.ndarray, core.Segmentation]:  # fmt: skip
    """A method's cuts on a take (the periodicity baseline reads the default segmentation's trajectory);
    ``heading``: the columns that turn with the body's heading, which the kinds are read without; ``mirror``:
    the columns' mirror left for right (:func:`core.mirror.of_columns`)."""
    if method == "hcc+ repetitions":
        seg = core.segment(X, fps, level="repetition", heading=heading, mirror=mirror)
        return seg.boundaries, seg
    if method == "recurrence":
        seg = core.segment(X, fps)
        return recurrence.cuts(seg)[0], seg
    if method == "periodicity":
        seg = core.segment(X, fps)
        return periodic_cuts(seg.trajectory, fps), seg
    seg = core.segment(X, fps, method=method)
    return seg.boundaries, seg


def score(method: str, takes: list[RepeatedTake]) -> dict[str, float]:
    """Pooled F1 (strict and phase-free, at the quarter-repetition tolerance; phase-free and strict at 1/3 s)
    and the share of bouts counted exactly."""
    hits = {"strict": [0, 0, 0], "free": [0, 0, 0], "third": [0, 0, 0], "third strict": [0, 0, 0], "chance": [0, 0, 0]}
    exact: list[bool] = []
    whole: list[bool] = []
    rng = np.random.default_rng(0)
    for take in takes:
        found, seg = cuts(method, take.features, take.fps)
        tol = tolerance(take)
        n = len(take.features)
        for _ in range(CHANCE_DRAWS):  # the same cuts, circularly shifted: placed without looking
            m = evaluate.match((found + rng.integers(n)) % n, take.truth, tol)
            hits["chance"][0] += m.matched / CHANCE_DRAWS
            hits["chance"][1] += m.predicted / CHANCE_DRAWS
            hits["chance"][2] += m.reference / CHANCE_DRAWS
        for key, pred, t in (("strict", found, tol), ("free", phase_free(found, take, tol), tol),
                             ("third", phase_free(found, take, take.fps / 3), take.fps / 3),
                             ("third strict", found, take.fps / 3)):  # fmt: skip
            m = evaluate.match(pred, take.truth, t)
            hits[key][0] += m.matched
            hits[key][1] += m.predicted
            hits[key][2] += m.reference
        if method == "hcc+ repetitions":
            exact += counts_exact(seg, take)
            whole += one_bout(seg, take)
    out = {k: 2 * tp / (p + r) if p + r else 1.0 for k, (tp, p, r) in hits.items()}
    out["exact"] = float(np.mean(exact)) if exact else float("nan")
    out["one bout"] = float(np.mean(whole)) if whole else float("nan")
    return out


def synthetic_table(seeds: tuple[int, ...] = EVAL_SEEDS) -> str:
    """Per regime: HCC+ at the repetition level (strict, phase-free, phase-free at 1/3 s, chance, counts
    exact), and every other method's phase-free F1 with its cuts read as repetition cuts."""
    head = ["regime", "strict", "phase-free", "at 1/3 s", "chance", "count exact", "one bout", *METHODS[1:]]
    rows = ["| " + " | ".join(head) + " |", "|---|" + "---:|" * (len(head) - 1)]
    for regime in (*REGIMES, *LATER):
        takes = [generate(regime, s) for s in seeds]
        ours = score(METHODS[0], takes)
        others = [f"{score(m, takes)['free']:.3f}" for m in METHODS[1:]]
        name = f"{regime.name} (built later)" if regime in LATER else regime.name
        rows.append(f"| {name} | {ours['strict']:.3f} | **{ours['free']:.3f}** | {ours['third']:.3f} | "
                    f"{ours['chance']:.3f} | {ours['exact']:.2f} | {ours['one bout']:.2f} | " + " | ".join(others)
                    + " |")  # fmt: skip
    return "\n".join(rows)


def regimes_text() -> str:
    return "\n".join(f"- *{r.name}*: {r.description}" for r in (*REGIMES, *LATER))


@functools.cache
def tuning_takes() -> dict[str, list[RepeatedTake]]:
    """Every regime's takes on the tuning seeds, made once for all the tables that choose a constant."""
    return {r.name: [generate(r, s) for s in TUNE_SEEDS] for r in REGIMES}


@contextlib.contextmanager
def constants(module: ModuleType, **values: object) -> Iterator[None]:
    """``module``'s constants set to ``values`` for the block, and put back after it."""
    kept = {name: getattr(module, name) for name in values}
    try:
        for name, value in values.items():
            setattr(module, name, value)
        yield
    finally:
        for name, value in kept.items():
            setattr(module, name, value)


def phase_table(seeds: tuple[int, ...] = EVAL_SEEDS) -> str:
    """The two phase rules side by side (strict F1, phase-free F1, counts exact), every regime pooled."""
    takes = [generate(r, s) for r in REGIMES for s in seeds]
    rows = ["| phase rule | strict | phase-free | count exact |", "|---|---:|---:|---:|"]
    for rule, text in (("start", "where the first full repetition starts (shipped)"),
                       ("slowest", "the slowest point of the cycle")):  # fmt: skip
        with constants(core.repetitions, PHASE=rule):
            got = score(METHODS[0], takes)
        rows.append(f"| {text} | {got['strict']:.3f} | {got['free']:.3f} | {got['exact']:.2f} |")
    return "\n".join(rows)


def tolerance_table(values: tuple[float, ...] = (0.35, 0.4, 0.42, 0.44, 0.46, 0.47, 0.5, 0.55)) -> str:
    """How the kinds' two tolerances were chosen: each value's ARI per person with it as the library's
    (``core.kinds.LIBRARY_TOLERANCE``, what ``core.group`` uses), and its worst phase-free F1 over the
    repeated-work tuning seeds with it as a take's own (``core.kinds.TOLERANCE``)."""
    takes = tuning_takes()
    people = labels.people(_labelled()[0])
    head = [f"ARI {p}" for p in people] + [f"ARI {p}, six movements" for p in people]
    rows = ["| tolerance | " + " | ".join(head) + " | worst regime (tuning seeds) |",
            "|---:|" + "---:|" * (len(head) + 1)]  # fmt: skip
    for value in values:
        with constants(core.kinds, LIBRARY_TOLERANCE=value):
            got = _per_person()
        with constants(core.kinds, TOLERANCE=value):
            worst = min(score(METHODS[0], t)["free"] for t in takes.values())
        ari = [g["all"][0] for g in got] + [g["six"][0] for g in got]
        shipped = [name for name, v in (("library", core.kinds.LIBRARY_TOLERANCE), ("a take", core.kinds.TOLERANCE))
                   if v == value]  # fmt: skip
        mark = f" (shipped: {', '.join(shipped)})" if shipped else ""
        rows.append(f"| {value:g}{mark} | " + " | ".join(f"{a:.3f}" for a in ari) + f" | {worst:.3f} |")
    return "\n".join(rows)


def detail_table(values: tuple[float, ...] = (0.8, 0.9, 0.95, 0.99, 1.0)) -> str:
    """How much of each take kinds across takes are read in (``core.pca.DETAIL_VARIANCE``): each share's ARI
    per person, over every labelled segment and over the six movements, beside the k-means baseline in the
    same space (a take's own cuts and kinds never depend on it)."""
    people = labels.people(_labelled()[0])
    head = [f"ARI {p}" for p in people] + [f"{p}, six movements" for p in people]
    head += [f"k-means {p}, six" for p in people]
    rows = ["| detail | " + " | ".join(head) + " |", "|---:|" + "---:|" * len(head)]
    for value in values:
        with constants(core.pca, DETAIL_VARIANCE=value):
            got = _per_person()
        ari = [g["all"][0] for g in got] + [g["six"][0] for g in got] + [g["six"][1] for g in got]
        mark = " (shipped)" if value == core.pca.DETAIL_VARIANCE else ""
        name = "the take's own share" if value == core.Settings().variance else f"{value:g}"
        rows.append(f"| {name}{mark} | " + " | ".join(f"{a:.3f}" for a in ari) + " |")
    return "\n".join(rows)


def window_table(values: tuple[float, ...] = (2.0, 4.0, 8.0, 1e9)) -> str:
    """How the tempo's window was chosen: each length's phase-free F1 per regime on the repeated-work tuning
    seeds, and how many real takes (pick-and-place and tests/data) it filters above the setting's cutoff."""
    from mocapseg.core import features
    from mocapseg.dev import bvh

    takes = tuning_takes()
    real = [(labels.rotation_features(r.markers), labels.FPS) for r in labels.load()]
    for path in sorted((synthetic.ROOT / "tests" / "data").glob("*.bvh")):
        take = bvh.read(path)
        real.append((features.stack(take.bones()), take.fps))
    rows = ["| window | " + " | ".join(takes) + " | worst | real takes above 3 Hz |",
            "|---:|" + "---:|" * (len(takes) + 2)]  # fmt: skip
    for value in values:
        with constants(core.tempo, WINDOW_S=value):
            f1 = [score(METHODS[0], t)["free"] for t in takes.values()]
            raised = sum(core.segment(X, fps).cutoff_hz > core.Settings().cutoff_hz for X, fps in real)
        shipped = " (shipped)" if value == core.tempo.WINDOW_S else ""
        name = "whole take" if value >= 1e9 else f"{value:g} s{shipped}"
        rows.append(f"| {name} | " + " | ".join(f"{v:.3f}" for v in f1)
                    + f" | {min(f1):.3f} | {raised} of {len(real)} |")  # fmt: skip
    return "\n".join(rows)


def _trials(trials: list[tuple[str, ModuleType, dict[str, object]]]) -> Iterator[tuple[str, list[dict[str, float]]]]:
    """Each trial's name and its scores per regime on the tuning seeds, with its module's constants changed."""
    takes = tuning_takes()
    for name, module, change in trials:
        with constants(module, **change):
            yield name, [score(METHODS[0], t) for t in takes.values()]


def _trials_head() -> list[str]:
    takes = tuning_takes()
    return ["| rule | " + " | ".join(takes) + " | worst |", "|---|" + "---:|" * (len(takes) + 1)]


def anchored_table() -> str:
    """How the rule for repetitions of varying content was chosen: phase-free F1 (and counts exact) per regime
    on the tuning seeds, without it, as shipped, and with one constant changed at a time."""
    r = core.repetitions
    trials = [("without it", r, {"MIN_VARYING": 10**9}), ("shipped", r, {}), ("steady within 1.5x", r, {"STEADY": 1.5}),
              ("steady within 2x", r, {"STEADY": 2.0}), ("steady within 3x", r, {"STEADY": 3.0}),
              ("sharing half the kinds", r, {"SHARED_KINDS": 0.5}),
              ("taken only when it covers 1.5x as much as an exact repeat", r, {"ANCHORED_OVER": 1.5})]  # fmt: skip
    rows = _trials_head()
    for name, got in _trials(trials):
        rows.append(f"| {name} | " + " | ".join(f"{g['free']:.3f} ({g['exact']:.2f})" for g in got)
                    + f" | {min(g['free'] for g in got):.3f} |")  # fmt: skip
    return "\n".join(rows)


def hold_table(values: tuple[float, ...] = (float("inf"), 0.0, 0.1, 0.15, 0.2, 0.25, 0.3)) -> str:
    """How long a hold a bout is re-phased from was chosen (``core.repetitions.HOLD_S``): strict F1 per regime on
    the tuning seeds, the worst of them strict and phase-free, and out of sample the worst strict F1 at 1/3 s of
    the repeated work built another way (bench/periodic.py, never used to choose it)."""
    import periodic

    built_apart = {v.name: [periodic.generate(v, s) for s in periodic.SEEDS] for v in periodic.VARIANTS}
    rows = _trials_head()
    rows[0] += " worst phase-free | built another way: worst at 1/3 s strict |"
    rows[1] += "---:|---:|"
    trials = [("never (no hold is long enough)" if v == float("inf") else f"{v:g} s", core.repetitions, {"HOLD_S": v})
              for v in values]  # fmt: skip
    shipped = f"{core.repetitions.HOLD_S:g} s"
    for name, got in _trials(trials):  # each trial's constant holds while its scores are read
        other = {k: score(METHODS[0], t)["third strict"] for k, t in built_apart.items()}
        worst = min(other, key=other.get)
        strict = [g["strict"] for g in got]
        mark = " (shipped)" if name == shipped else ""
        rows.append(f"| {name}{mark} | " + " | ".join(f"{g:.3f}" for g in strict) + f" | {min(strict):.3f} | "
                    f"{min(g['free'] for g in got):.3f} | {other[worst]:.3f} ({worst}) |")  # fmt: skip
    return "\n".join(rows)


def fast_table() -> str:
    """How a fast rhythm's two rules were chosen: phase-free F1 per regime on the tuning seeds as shipped, with
    its own components not kept in the PCA (``core.pca.FAST_SHARE``), and with one constant changed."""
    trials = [("shipped", core.tempo, {}),
              ("its components not kept", core.pca, {"FAST_SHARE": float("inf")}),
              ("components carrying a tenth of its velocity kept too", core.pca, {"FAST_SHARE": 0.1}),
              ("cutoffs cross-faded over 0.25 s", core.tempo, {"RAMP_S": 0.25}),
              ("cutoffs cross-faded over 2 s", core.tempo, {"RAMP_S": 2.0})]  # fmt: skip
    rows = _trials_head()
    for name, got in _trials(trials):
        free = [g["free"] for g in got]
        rows.append(f"| {name} | " + " | ".join(f"{g:.3f}" for g in free) + f" | {min(free):.3f} |")
    return "\n".join(rows)


# --- gait cycles of real walks ----------------------------------------------------------------------

#: the walks in tests/data and their feet (left, right), as the files name them
WALKS = {"12_01": ("LeftFoot", "RightFoot"), "131_01": ("LeftAnkle", "RightAnkle"),
         "131_02": ("LeftAnkle", "RightAnkle")}  # fmt: skip


def foot_contacts(height: np.ndarray, fps: float) -> np.ndarray:
    """Rows where the foot comes down: the start of each run, 0.1 s or longer, of the foot low (within a fifth
    of its range above its lowest) and slow (under a third of its 90th-percentile speed); a run starting
    within 0.4 s of the previous one's start is the same step."""
    from mocapseg.core.baselines import runs
    from mocapseg.dev import kinematics

    low = kinematics.down(height)
    speed_ = np.abs(np.gradient(height)) * fps
    slow = speed_ < np.percentile(speed_, 90) / 3
    out: list[int] = []
    for a, b in runs(low & slow):
        if b - a + 1 >= 0.1 * fps and a > 0 and (not out or a - out[-1] >= 0.4 * fps):
            out.append(a)
    return np.array(out, dtype=np.int64)


def _take(name: str, feet: tuple[str, ...]) -> tuple[np.ndarray, float, dict[str, np.ndarray]]:
    """A take's features, frame rate and each foot's height per row, from the BVH (its reference pose left
    out)."""
    from mocapseg.core import features
    from mocapseg.dev import bvh, kinematics

    path = synthetic.ROOT / "tests" / "data" / f"{name}.bvh"
    X = features.stack(bvh.read(path).bones())
    positions, fps = kinematics.positions(path, feet)
    skip = 1 if name in synthetic.REFERENCE_POSE_TAKES else 0
    return X[skip:], fps, {foot: positions[foot][skip:, 1] for foot in feet}


def mirror_of(name: str) -> tuple[np.ndarray, np.ndarray] | None:
    """The mirror of a bundled take's feature columns, left for right (:func:`core.mirror.of_columns`)."""
    from mocapseg.dev import bvh

    return core.mirror.of_columns(bvh.read(synthetic.ROOT / "tests" / "data" / f"{name}.bvh").columns())


def gait(name: str) -> tuple[np.ndarray, float, np.ndarray]:
    """A walk's features, frame rate and gait-cycle starts (the left foot's contacts), from the BVH."""
    X, fps, height = _take(name, WALKS[name])
    return X, fps, foot_contacts(height[WALKS[name][0]], fps)


#: takes of forward jumps in ``tests/data``, with their feet
JUMPS = {"01_01": ("LeftFoot", "RightFoot")}
#: a jump lands where both feet come down within this many seconds of each other ...
TOGETHER = 0.1
#: ... and a run of jumps goes on while the next lands within this many seconds (a turn between runs is longer)
RUN_GAP = 2.5


def jumps(name: str) -> tuple[np.ndarray, float, list[np.ndarray]]:
    """A take's features, frame rate and its runs of jumps, each the rows where a jump lands (both feet come
    down together, :data:`TOGETHER`), from the BVH; a cycle runs from one landing to the next."""
    X, fps, height = _take(name, JUMPS[name])
    return X, fps, _landings(height, fps, JUMPS[name])


def _landings(height: dict[str, np.ndarray], fps: float, feet: tuple[str, str]) -> list[np.ndarray]:
    """The runs of jumps (:func:`jumps`) the feet's heights give."""
    left, right = (foot_contacts(height[foot], fps) for foot in feet)
    land: list[int] = []
    for a in left.tolist() if right.size else []:
        b = int(right[np.argmin(np.abs(right - a))])  # the right foot's nearest contact
        if abs(b - a) <= TOGETHER * fps:
            land.append(min(a, b))
    runs = np.split(np.array(land, dtype=np.int64), np.flatnonzero(np.diff(land) > RUN_GAP * fps) + 1)
    return [r for r in runs if len(r) >= 3]


def _cycles_f1(found: np.ndarray, fps: float, runs: list[np.ndarray], period: float) -> float:
    """Phase-free F1 of ``found`` against the cycle starts of ``runs``, pooled, each run scored inside itself
    (from half a cycle before its first start to half a cycle after its last) at a quarter of ``period``."""
    tol = quarter(period, fps)
    matched = predicted = reference = 0
    for truth in runs:
        lo, hi = truth[0] - period / 2, truth[-1] + period / 2
        inside = found[(found > lo) & (found < hi)]
        # the truth holds only cycle starts, not where the run ends: every cut scored moves with the one offset
        # (phase_free leaves a bout's first and last tolerance alone, as a synthetic bout's ends are fixed)
        take = RepeatedTake(np.empty((0, 0)), fps, truth, (Bout(lo - tol, hi + tol, len(truth) - 1, period),), "")
        m = evaluate.match(phase_free(inside, take, tol), truth, tol)
        matched, predicted, reference = matched + m.matched, predicted + m.predicted, reference + m.reference
    return 2 * matched / (predicted + reference) if predicted + reference else 1.0


#: a BVH's root joint comes first, as an AMC's root does (dev/amc.py): its four quaternion columns turn with the
#: body's heading, as the add-on reads them (``core.segment(..., heading=...)``)
ROOT = range(4)


def _gait_takes() -> list[tuple[str, str, np.ndarray, float, list[np.ndarray]]]:
    """The bundled walks and takes of jumps: name, what repeats, features, frame rate and runs of cycle starts."""
    takes = [(name, "walk (left foot down)", *gait(name)) for name in WALKS]
    takes = [(n, what, X, fps, [truth]) for n, what, X, fps, truth in takes]
    return takes + [(name, "forward jumps (both feet down)", *jumps(name)) for name in JUMPS]


def gait_scores() -> list[tuple[str, float]]:
    """Per bundled walk and take of jumps: the shipped repetition level's phase-free F1 against its cycles."""
    out = []
    for name, _, X, fps, runs in _gait_takes():
        period = float(np.median(np.concatenate([np.diff(r) for r in runs])))
        found, _ = cuts(METHODS[0], X, fps, heading=ROOT, mirror=mirror_of(name))
        out.append((name, _cycles_f1(found, fps, runs, period)))
    return out


def gait_table() -> str:
    """Per walk and per take of jumps: the cycles the feet give, the repetitions found, and every method's
    phase-free F1 against the cycle starts (inside each run of cycles), at a quarter of the median cycle
    (0.1-1/3 s)."""
    head = ["take", "what repeats", "cycles (feet)", "repetitions found", *[f"{m} F1" for m in METHODS]]
    rows = ["| " + " | ".join(head) + " |", "|---|---|---:|---:|" + "---:|" * len(METHODS)]
    for name, what, X, fps, runs in _gait_takes():
        period = float(np.median(np.concatenate([np.diff(r) for r in runs])))
        cells = []
        found_reps = 0
        for method in METHODS:
            found, seg = cuts(method, X, fps, heading=ROOT, mirror=mirror_of(name))
            cells.append(f"{_cycles_f1(found, fps, runs, period):.3f}")
            if method == METHODS[0]:
                found_reps = int((seg.repetitions > 0).sum())
        cycles = sum(len(r) - 1 for r in runs)
        rows.append(f"| {name} | {what} | {cycles} | {found_reps} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def ground_table() -> str:
    """Per take of jumps: the jumps the feet give, the repetitions found, and where each repetition starts: with
    both feet down, with one, or in the air (the feet's heights from the BVH, :func:`mocapseg.dev.kinematics.down`)."""
    from mocapseg.dev import kinematics

    rows = ["| take | jumps (feet) | repetitions found | starting with both feet down | with one foot down | "
            "in the air | their first frames |", "|---|---:|---:|---:|---:|---:|---|"]  # fmt: skip
    for name, feet in JUMPS.items():
        X, fps, height = _take(name, feet)
        _, seg = cuts(METHODS[0], X, fps, heading=ROOT, mirror=mirror_of(name))
        starts = np.array([a for (a, _), n in zip(seg.segments, seg.repetitions, strict=True) if n], dtype=np.int64)
        down = np.sum([kinematics.down(height[f])[starts] for f in feet], axis=0) if starts.size else np.zeros(0)
        rows.append(f"| {name} | {sum(len(r) for r in _landings(height, fps, feet))} | {len(starts)} | "
                    f"{int((down == 2).sum())} | {int((down == 1).sum())} | {int((down == 0).sum())} | "
                    f"{', '.join(map(str, starts.tolist()))} |")  # fmt: skip
    return "\n".join(rows)


#: rows between two of the starts a walk is also read from, across its first stride (:func:`stride_table`)
TRIM_STEP = 10


def _stride_starts(X: np.ndarray, fps: float, mirror: tuple[np.ndarray, np.ndarray] | None,
                   skip: int = 0) -> tuple[np.ndarray, int]:  # fmt: skip
    """The rows (of the whole take) where the repetition level cuts a repetition's start, the take read from row
    ``skip`` on (``mirror``: its columns' :func:`mirror_of`), and how many repetitions it finds."""
    _, seg = cuts(METHODS[0], X[skip:], fps, heading=ROOT, mirror=mirror)
    starts = [a + skip for (a, _), n in zip(seg.segments, seg.repetitions, strict=True) if n and a > 0]
    return np.array(starts, dtype=np.int64), int((seg.repetitions > 0).sum())


def _at_contacts(starts: np.ndarray, contacts: dict[str, np.ndarray], tol: float) -> dict[str, int]:
    """Per foot: how many of ``starts`` lie within ``tol`` rows of one of its ``contacts``."""
    return {f: int(sum(np.abs(c - a).min() <= tol for a in starts.tolist())) for f, c in contacts.items()}


def stride_table() -> str:
    """Per walk: the strides the feet give, the repetitions found, and how many of the cuts where a repetition
    starts lie within a quarter of the median stride of a contact of one foot (the foot most of them are at; a
    stride starts where a foot comes down, :func:`foot_contacts`); and the same over the walk read from every
    :data:`TRIM_STEP`-th row of its first stride on (the phase should not depend on where a take begins)."""
    rows = ["| take | strides (left foot) | repetitions found | starts cut | at a foot's contact | the foot | "
            f"their frames | read from every {TRIM_STEP}th frame of the first stride on: starts at a contact |",
            "|---|---:|---:|---:|---:|---|---|---:|"]  # fmt: skip
    for name, feet in WALKS.items():
        X, fps, height = _take(name, feet)
        contacts = {foot: foot_contacts(height[foot], fps) for foot in feet}
        left = contacts[feet[0]]
        tol = quarter(float(np.median(np.diff(left))), fps)
        mirror = mirror_of(name)  # read from the BVH once, not once a reading
        starts, found = _stride_starts(X, fps, mirror)
        at = _at_contacts(starts, contacts, tol)
        foot = max(feet, key=lambda f: at[f])
        trimmed = [_stride_starts(X, fps, mirror, skip)[0] for skip in range(int(left[0]), int(left[1]), TRIM_STEP)]
        hit = sum(max(_at_contacts(t, contacts, tol).values()) for t in trimmed)
        rows.append(f"| {name} | {len(left) - 1} | {found} | {len(starts)} | {at[foot]} | "
                    f"{foot if at[foot] else '-'} | {', '.join(map(str, starts.tolist()))} | "
                    f"{hit} of {sum(len(t) for t in trimmed)} |")  # fmt: skip
    return "\n".join(rows)


#: frames of the minimum-jerk move that joins one recording's last pose to the next one's first
BRIDGE = 30


def task_take(recordings: list) -> RepeatedTake:
    """One person's pick-and-place recordings end to end, each joined to the next by a :data:`BRIDGE`-frame
    move from its last pose to the next one's first: a real task repeated, each repetition starting where
    its first labelled movement starts (the recordings are cut to their labels)."""
    pieces: list[np.ndarray] = []
    starts: list[int] = []
    t = 0
    for rec in recordings:
        X = labels.rotation_features(rec.markers)
        if pieces:
            a, b = pieces[-1][-1], X[0]
            pieces.append(a + synthetic.min_jerk(np.arange(1, BRIDGE + 1) / BRIDGE)[:, None] * (b - a))
            t += BRIDGE
        starts.append(t)
        pieces.append(X)
        t += len(X)
    ends = [*starts, t - 1]
    bout = Bout(0.0, float(t - 1), len(recordings), float(np.median(np.diff(ends))))
    return RepeatedTake(np.concatenate(pieces), labels.FPS, np.array(starts[1:], dtype=np.int64), (bout,), "")


def task_table() -> str:
    """Per person: the pick-and-place task repeated (:func:`task_take`), the repetitions found, F1 of their
    starts at 1/3 s (strict, phase-free), chance, and the best other method."""
    recordings = labels.load()
    rows = ["| person | repetitions (recordings) | repetitions found | strict F1 | phase-free F1 | chance | "
            "best other (phase-free) |", "|---|---:|---:|---:|---:|---:|---|"]  # fmt: skip
    for person, idx in labels.people(recordings).items():
        take = task_take([recordings[i] for i in idx])
        seg = core.segment(take.features, take.fps, level="repetition")
        ours = score(METHODS[0], [take])
        others = {m: score(m, [take])["free"] for m in METHODS[1:]}
        best = max(others, key=others.get)
        rows.append(f"| {person} | {len(idx)} | {int((seg.repetitions > 0).sum())} | {ours['third strict']:.3f} | "
                    f"{ours['third']:.3f} | {ours['chance']:.3f} | {best} {others[best]:.3f} |")  # fmt: skip
    return "\n".join(rows)


# --- kinds against people --------------------------------------------------------------------------


def adjusted_rand(a: list, b: list) -> float:
    """The adjusted Rand index of two labellings of the same items (Hubert and Arabie)."""
    _, ia = np.unique(a, return_inverse=True)
    _, ib = np.unique(b, return_inverse=True)
    table = np.zeros((ia.max() + 1, ib.max() + 1))
    np.add.at(table, (ia, ib), 1)

    def pairs(x: np.ndarray) -> float:
        return float((x * (x - 1) / 2).sum())

    index, rows, cols, total = pairs(table), pairs(table.sum(1)), pairs(table.sum(0)), len(ia) * (len(ia) - 1) / 2
    expected = rows * cols / total
    best = (rows + cols) / 2
    return (index - expected) / (best - expected) if best != expected else 1.0


def _people_segments(recordings: list, segs: list[core.Segmentation]) -> list[tuple[np.ndarray, core.Segmentation]]:
    """Each recording with a segmentation whose segments are the labelled ones (and the gaps between them)."""
    out = []
    for rec, seg in zip(recordings, segs, strict=True):
        edges = np.array(sorted({e for a, b, _ in rec.labelled for e in (a, b)} - {0, rec.frames - 1}))
        out.append(dataclasses.replace(seg, boundaries=edges, strengths=np.zeros(len(edges))))
    return out


def _named(rec, seg: core.Segmentation) -> list[int | None]:
    """Per segment of ``seg``: the index of the labelled segment it is, or None (a gap)."""
    where = {(a, b): i for i, (a, b, _) in enumerate(rec.labelled)}
    return [where.get((a, b)) for a, b in seg.segments]


def _kmeans(points: np.ndarray, k: int, seed: int = 0) -> np.ndarray:
    best, score = None, np.inf
    for r in range(10):
        centres, labels = kmeans2(points, k, seed=seed + r, minit="++")
        inertia = float(((points - centres[labels]) ** 2).sum())
        if inertia < score:
            best, score = labels, inertia
    return best


def kinds_scores(recordings: list, features: list[np.ndarray]) -> dict[str, tuple[float, float, int, int]]:
    """ARI of :func:`core.group`'s kinds, and of the k-means baseline given the true number of kinds, over
    the labelled segments of ``recordings`` pooled; and how many kinds were found and how many labels: over
    every labelled segment ("all") and over the six movements alone, ``idle`` left out ("six")."""
    segs = _people_segments(recordings, [core.segment(X, labels.FPS) for X in features])
    found = core.group(list(zip(features, segs, strict=True)))
    # the baseline: each labelled segment's start pose, end pose and direction in the same shared space
    spaces = core.kinds.shared_space([(s.detail, s.basis, s.centre) for s in segs], segs[0].settings.variance)
    truth, ours, points = [], [], []
    for rec, seg, k, Y in zip(recordings, segs, found, spaces, strict=True):
        for j, i in enumerate(_named(rec, seg)):
            if i is not None:
                truth.append(rec.labelled[i][2])
                ours.append(int(k[j]))
                a, b = seg.segments[j]
                d = Y[b] - Y[a]
                points.append(np.concatenate([Y[a], Y[b], d / max(np.linalg.norm(d), 1e-12)]))
    truth, ours, points = np.array(truth), np.array(ours), np.array(points)
    out = {}
    for name, keep in (("all", np.ones(len(truth), dtype=bool)), ("six", truth != "idle")):
        t, o, p = truth[keep].tolist(), ours[keep].tolist(), points[keep]
        baseline = _kmeans((p - p.mean(0)) / np.maximum(p.std(0), 1e-12), len(set(t)))
        out[name] = (adjusted_rand(t, o), adjusted_rand(t, baseline.tolist()), len(set(o)), len(set(t)))
    return out


@functools.cache
def _labelled() -> tuple[list, list[np.ndarray]]:
    """The pick-and-place recordings and their rotation-like features, read once for every kinds table."""
    recordings = labels.load()
    return recordings, [labels.rotation_features(r.markers) for r in recordings]


def _per_person() -> list[dict[str, tuple[float, float, int, int]]]:
    """:func:`kinds_scores` of each person's recordings, with the constants as they stand."""
    recordings, feats = _labelled()
    people = labels.people(recordings).values()
    return [kinds_scores([recordings[i] for i in idx], [feats[i] for i in idx]) for idx in people]


def kinds_table() -> str:
    """ARI per person and over both people, on the rotation-like features: over every labelled segment, and
    over the six movements alone (``idle`` left out)."""
    recordings, feats = _labelled()
    rows = ["| takes | kinds found | ARI (core.group) | ARI (k-means, true k) | six movements: kinds found | "
            "ARI (core.group) | ARI (k-means, k = 6) |", "|---|---:|---:|---:|---:|---:|---:|"]  # fmt: skip
    groups = {**labels.people(recordings), "both people": list(range(len(recordings)))}
    for name, idx in groups.items():
        recs = [recordings[i] for i in idx]
        scores = kinds_scores(recs, [feats[i] for i in idx])
        ours, base, found, true = scores["all"]
        six, six_base, six_found, _ = scores["six"]
        rows.append(f"| {name} ({len(idx)} takes) | {found} (labels: {true}) | {ours:.3f} | {base:.3f} | "
                    f"{six_found} | {six:.3f} | {six_base:.3f} |")  # fmt: skip
    return "\n".join(rows)


if __name__ == "__main__":
    print(gait_table())
    print(ground_table())
    print(stride_table())
    print(task_table())
    print(kinds_table())
    print(synthetic_table())
    print(phase_table())
    print(tolerance_table())
    print(detail_table())
    print(window_table())
    print(anchored_table())
    print(hold_table())
    print(fast_table())
