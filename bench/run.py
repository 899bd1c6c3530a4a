"""The benchmark behind the README's tables: quality like the paper's Table 1, speed like its Table 2.

    make bench        (or: .venvs/dev/bin/python bench/run.py [--quick])

Writes bench/results.md, bench/f1.png and bench/time.png, and prints the tables.

- Real human primitive labels (bench/labels.py): fifteen pick-and-place
  recordings of two people, every method at its defaults and with its
  settings chosen on the other person, with the chance level beside it.
- Semi-synthetic takes with known boundaries (bench/synthetic.py), eleven
  regimes, evaluation seeds 0-4; every method's free parameter (and HCC+'s)
  was chosen on the separate tuning seeds 100-103.
- How the two people mark a pause (bench/pauses.py), repeated work built
  another way (bench/periodic.py) and nested repetitions (bench/nested.py),
  never used to choose a constant.
- Real CMU takes without labels: boundaries per second and stability (the
  same take at 120 fps and resampled to 60 fps, and with small noise added).
- Speed: every method on the same 6250 CMU frames, and HCC from 10^3 to 10^6 rows.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import activities
import another_person
import labels
import nested
import numpy as np
import pauses
import periodic
import periods
import recurrence
import repetitions
import ruptures
import speed
import synthetic
import tune_hccplus
from scipy import signal

from mocapseg import core
from mocapseg.core import baselines, features
from mocapseg.dev import bvh, evaluate

HERE = Path(__file__).resolve().parent

EVAL_SEEDS = synthetic.EVAL_SEEDS
TUNE_SEEDS = synthetic.TUNE_SEEDS
TOLERANCE_FRAMES_AT_60 = 10
STABILITY_TOLERANCE_S = 1 / 6


# --- methods: each maps a reduced trajectory to boundary rows ---------------------------------


def kernel_cpd(Z: np.ndarray, fps: float, pen: float) -> np.ndarray:
    """ruptures KernelCPD, linear kernel, on the velocities; ``pen`` relative to their total variance."""
    V = np.diff(Z, axis=0)
    scale = float(np.sum(np.var(V, axis=0))) or 1.0
    bkps = ruptures.KernelCPD(kernel="linear", min_size=3).fit(V).predict(pen=pen * scale)
    return np.array(bkps[:-1], dtype=np.int64)


def bottom_up(Z: np.ndarray, fps: float, pen: float) -> np.ndarray:
    """ruptures BottomUp with the continuous piecewise-linear cost; ``pen`` relative to second-difference power."""
    scale = float(np.sum(np.var(np.diff(Z, n=2, axis=0), axis=0))) or 1.0
    bkps = ruptures.BottomUp(model="clinear", min_size=3, jump=1).fit(Z).predict(pen=pen * scale)
    return np.array(bkps[:-1], dtype=np.int64)


#: name -> (function(Z, fps, parameter), grid of the parameter to tune, or None)
METHODS = {
    "hcc+": (lambda Z, fps, _: core.hccplus.boundaries(Z, fps, core.Settings().threshold), None),
    "hcc": (lambda Z, fps, _: core.hcc.boundaries(Z), None),
    "velocity": (lambda Z, fps, p: baselines.velocity_boundaries(Z, p), (0.05, 0.1, 0.2, 0.3, 0.4, 0.5)),
    "curvature": (lambda Z, fps, p: baselines.curvature_boundaries(Z, fps, p), (1.5, 2, 3, 4, 6, 8, 12)),
    "kernelcpd": (kernel_cpd, (3, 10, 30, 100, 300, 1000)),
    "bottomup": (bottom_up, (10, 30, 100, 300, 1000, 3000)),
}


def reduce(X: np.ndarray, fps: float) -> np.ndarray:
    """Every method sees the same filtered, PCA-reduced trajectory."""
    return core.pca.reduce(core.lowpass.lowpass(X, fps, 3.0, 5), 0.8).Z


# --- synthetic quality --------------------------------------------------------------------------


def synthetic_takes(seeds) -> list[tuple[np.ndarray, synthetic.Synthetic]]:
    takes = [synthetic.generate(regime, seed) for regime in synthetic.REGIMES for seed in seeds]
    return [(reduce(t.features, t.fps), t) for t in takes]


def tolerance(take: synthetic.Synthetic) -> float:
    return evaluate.frames_tolerance(take.fps, TOLERANCE_FRAMES_AT_60)


def scores(method: str, param, takes) -> dict[str, list[tuple[evaluate.Match, int]]]:
    """Per regime: each take's match, and how many cuts fell inside its long holds."""
    fn, _ = METHODS[method]
    out: dict[str, list[tuple[evaluate.Match, int]]] = {}
    for Z, take in takes:
        found = fn(Z, take.fps, param)
        inside = synthetic.inside_holds(found, take, tolerance(take))
        out.setdefault(take.regime, []).append((evaluate.match(found, take.truth, tolerance(take)), inside))
    return out


def chance(method: str, param, takes, draws: int = 20) -> dict[str, float]:
    """Per regime: mean F1 of the method's cuts circularly shifted by a random offset within each take."""
    fn, _ = METHODS[method]
    rng = np.random.default_rng(0)
    out: dict[str, list[float]] = {}
    for Z, take in takes:
        found, n = fn(Z, take.fps, param), len(Z)
        f1 = [evaluate.match((found + rng.integers(n)) % n, take.truth, tolerance(take)).f1 for _ in range(draws)]
        out.setdefault(take.regime, []).append(float(np.mean(f1)))
    return {k: float(np.mean(v)) for k, v in out.items()}


def tune(tuning) -> dict[str, object]:
    chosen = {}
    for name, (_, grid) in METHODS.items():
        if grid is None:
            chosen[name] = None
            continue
        mean_f1 = {p: np.mean([m.f1 for ms in scores(name, p, tuning).values() for m, _ in ms]) for p in grid}
        chosen[name] = max(mean_f1, key=mean_f1.get)
    return chosen


def quality_table(chosen, evaluation) -> tuple[str, dict[str, dict[str, float]]]:
    """Regimes down, methods across: mean F1 per regime (the best in bold), cuts inside long holds, chance."""
    per = {name: scores(name, chosen[name], evaluation) for name in METHODS}
    f1 = {name: {r: float(np.mean([m.f1 for m, _ in v])) for r, v in per[name].items()} for name in METHODS}
    luck = chance("hcc+", None, evaluation)
    rows = []
    for regime in synthetic.REGIMES:
        best = max(f1[name][regime.name] for name in METHODS)
        cells = [f"**{f1[n][regime.name]:.3f}**" if f1[n][regime.name] == best else f"{f1[n][regime.name]:.3f}"
                 for n in METHODS]  # fmt: skip
        rows.append([regime.name, regime.description, *cells, f"{luck[regime.name]:.3f}"])
    rows.append(["mean", "", *(f"{np.mean(list(f1[n].values())):.3f}" for n in METHODS), ""])
    rows.append(["worst", "", *(f"{min(f1[n].values()):.3f}" for n in METHODS), ""])
    inside = [str(sum(i for v in per[n].values() for _, i in v)) for n in METHODS]
    rows.append([f"cuts inside holds of {synthetic.LONG_HOLD_S:g} s or more", "all takes", *inside, ""])
    params = ["-" if chosen[n] is None else str(chosen[n]) for n in METHODS]
    rows.append(["parameter (tuning seeds)", "", *params, ""])
    header = ["regime", "what varies", *METHODS, "chance (hcc+ shifted)"]
    return speed.table(header, rows), f1


def regime_table(takes) -> str:
    rows = []
    for regime in synthetic.REGIMES:
        mine = [t for _, t in takes if t.regime == regime.name]
        turns = np.concatenate([t.turns for t in mine])
        rows.append([
            regime.name, f"{regime.fps:g}", f"{np.mean([len(t.features) for t in mine]):.0f}",
            f"{np.mean([len(t.truth) for t in mine]):.0f}", ", ".join(sorted({t.skeleton for t in mine})),
            f"{np.percentile(turns, 5):.0f} / {np.median(turns):.0f} / {np.percentile(turns, 95):.0f}",
            f"{regime.noise:g}",
        ])  # fmt: skip
    header = ["regime", "fps", "frames", "boundaries", "skeletons", "turn 5 / 50 / 95 % (degrees)", "noise"]
    return speed.table(header, rows)


#: HCC+ with one cue taken away at a time (its constants, set so the cue never fires); merge angle in degrees
ABLATION = {
    "HCC (the paper)": None,
    "rests only (no dips)": ({"dip": 2.0, "stop": 2.0}, 30.0),
    "dips only (no rests)": ({"rest": 0.0}, 30.0),
    "rests cut once, never at both ends": ({"pause": 1e9}, 30.0),
    "movements end where the take's rest threshold says, not at a tenth of their own peak": ({"edge": 0.0}, 30.0),
    "deep dips merged like any other (no stops)": ({"stop": 2.0}, 30.0),
    "shallow dips kept in a take that mostly stops": ({"stops_per_slowing": math.inf}, 30.0),
    "no hierarchy (every dip kept)": ({}, 0.0),
    "HCC+ at 60 degrees": ({}, 60.0),
    "HCC+ at the paper's 90 degrees (no dips)": ({}, 90.0),
    "HCC+ (30 degrees)": ({}, 30.0),
}


def ablation_table(evaluation) -> str:
    """What each cue adds: F1 per person on the real labels (rotation-like, 1/6 s) and over the synthetic regimes."""
    recordings = labels.load()
    groups = labels.people(recordings)
    label_Z = [reduce(labels.rotation_features(r.markers), labels.FPS) for r in recordings]
    rows = []
    for name, variant in ABLATION.items():

        def cut(Z: np.ndarray, fps: float, variant=variant) -> np.ndarray:
            if variant is None:
                return core.hcc.boundaries(Z)
            constants, merge_angle = variant
            return core.hccplus.boundaries(Z, fps, core.settings.threshold(merge_angle), **constants)

        found = [cut(Z, labels.FPS) for Z in label_Z]
        real = [labels.pooled([found[i] for i in rows_of], [recordings[i] for i in rows_of], labels.TOLERANCES[0])[2]
                for rows_of in groups.values()]  # fmt: skip
        per: dict[str, list[float]] = {}
        for Z, take in evaluation:
            per.setdefault(take.regime, []).append(evaluate.match(cut(Z, take.fps), take.truth, tolerance(take)).f1)
        regime_f1 = {k: float(np.mean(v)) for k, v in per.items()}
        worst = min(regime_f1, key=regime_f1.get)
        rows.append([name, *(f"{f:.3f}" for f in real), f"{np.mean(list(regime_f1.values())):.3f}",
                     f"{regime_f1[worst]:.3f} ({worst})"])  # fmt: skip
    header = ["variant", *(f"{p} F1" for p in groups), "synthetic mean F1", "synthetic worst F1"]
    return speed.table(header, rows)


# --- real takes ---------------------------------------------------------------------------------


def real_take(name: str) -> tuple[np.ndarray, float]:
    take = bvh.read(HERE.parent / "tests" / "data" / f"{name}.bvh")
    X = features.stack(take.bones())
    return (X[1:] if name in synthetic.REFERENCE_POSE_TAKES else X), take.fps


def stability_table(chosen) -> tuple[str, dict[str, tuple[float, float]]]:
    """Every method sees the same resampled takes and the same three noise draws per take."""
    names = sorted(p.stem for p in (HERE.parent / "tests" / "data").glob("*.bvh"))
    takes = {}
    for i, name in enumerate(names):
        X, fps = real_take(name)
        draws = [X + np.random.default_rng(seed * 100 + i).normal(scale=0.005, size=X.shape) for seed in range(3)]
        # anti-aliased to 60 fps; the edges are extended along a line, since scipy's
        # default zero padding would invent a fast movement at both ends of every take
        half = signal.resample_poly(X, 1, 2, axis=0, padtype="line")
        takes[name] = (fps, reduce(X, fps), reduce(half, fps / 2), [reduce(d, fps) for d in draws], len(X))
    rows, summary = [], {}
    for method, (fn, _) in METHODS.items():
        per_s, resampled, noisy = [], [], []
        for fps, Z, Z_half, Z_noisy, frames in takes.values():
            seconds = fn(Z, fps, chosen[method]) / fps
            at_60 = fn(Z_half, fps / 2, chosen[method]) / (fps / 2)
            per_s.append(len(seconds) / (frames / fps))
            resampled.append(evaluate.match(at_60, seconds, STABILITY_TOLERANCE_S).f1)
            noisy.append(
                np.mean(
                    [
                        evaluate.match(fn(z, fps, chosen[method]) / fps, seconds, STABILITY_TOLERANCE_S).f1
                        for z in Z_noisy
                    ]
                )
            )
        summary[method] = (float(np.mean(resampled)), float(np.mean(noisy)))
        rows.append([
            method, f"{np.mean(per_s):.2f}", f"{min(per_s):.2f} - {max(per_s):.2f}",
            f"{np.mean(resampled):.3f}", f"{min(resampled):.2f}", f"{np.mean(noisy):.3f}", f"{min(noisy):.2f}",
        ])  # fmt: skip
    header = ["method", "boundaries/s", "range", "F1 120 vs 60 fps", "worst", "F1 clean vs noisy", "worst"]
    return speed.table(header, rows), summary


# --- speed --------------------------------------------------------------------------------------


def speed_table(chosen, repeats: int) -> tuple[str, dict[str, float]]:
    X, fps = speed.cmu_take("euler")
    paper = {"hcc": "24.83", "velocity": "3.68", "curvature": "7.43"}
    rows, seconds = [], {}
    for name, (fn, _) in METHODS.items():

        def run(fn=fn, name=name):
            return fn(reduce(X, fps), fps, chosen[name])

        t, found = speed.median_time(repeats, run)
        seconds[name] = t
        rows.append([name, f"{t * 1e3:.0f}", len(found), paper.get(name, "-")])
    header = ["method", "ms for 6250 x 93 (filter + PCA + method)", "boundaries", "paper, Matlab (s)"]
    return speed.table(header, rows), seconds


def plots(f1: dict[str, dict[str, float]], scaling: list[tuple[int, float]], per_method: dict[str, float]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(12, 4))
    names = list(f1)
    regimes = [r.name for r in synthetic.REGIMES]
    width = 0.8 / len(names)
    for i, name in enumerate(names):
        values = [f1[name][r] for r in regimes]
        ax.bar(np.arange(len(regimes)) + (i - len(names) / 2 + 0.5) * width, values, width, label=name)
    ax.set_xticks(range(len(regimes)), regimes, fontsize=8)
    ax.set_ylim(0, 1.05)
    ax.axhline(0.9, color="0.4", ls="--", lw=0.8)
    ax.set_ylabel(f"F1 (tolerance {TOLERANCE_FRAMES_AT_60} frames at 60 fps)")
    ax.set_title(f"Semi-synthetic takes, mean of seeds {EVAL_SEEDS[0]}-{EVAL_SEEDS[-1]}")
    ax.legend(ncols=len(names), fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.08), frameon=False)
    fig.tight_layout()
    fig.savefig(HERE / "f1.png", dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 4))
    n, t = zip(*scaling, strict=True)
    ax.loglog(n, t, "o-", label="core.hcc.boundaries (k = 8)")
    ax.loglog(n, np.array(n) * (t[0] / n[0]), ":", color="0.5", label="linear from 10^3")
    ax.set_xlabel("rows")
    ax.set_ylabel("seconds")
    ax.set_title("HCC time vs take length")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(HERE / "time.png", dpi=110)
    plt.close(fig)


def seeds(values: tuple[int, ...]) -> str:
    return ", ".join(map(str, values))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="scaling up to 10^5 rows only")
    args = ap.parse_args()
    started = time.perf_counter()
    real = labels.tables()
    tuning = synthetic_takes(TUNE_SEEDS)
    chosen = tune(tuning)
    evaluation = synthetic_takes(EVAL_SEEDS)
    quality, f1 = quality_table(chosen, evaluation)
    regimes = regime_table(evaluation)
    ablation = ablation_table(evaluation)
    tuning_text = tune_hccplus.report()
    marking = pauses.tables()
    repeated = repetitions.synthetic_table()
    built_apart = periodic.table()
    nesting = nested.table()
    candidate = recurrence.table()
    period_bouts = periods.bouts_table()
    period_places = periods.pick_and_place_table()
    period_cover = periods.coverage_table()
    period_return = periods.return_table()
    walks = repetitions.gait_table()
    ground = repetitions.ground_table()
    strides = repetitions.stride_table()
    task = repetitions.task_table()
    kinds_text = repetitions.kinds_table()
    kinds_tuning = repetitions.tolerance_table()
    kinds_detail = repetitions.detail_table()
    phases = repetitions.phase_table()
    windows = repetitions.window_table()
    anchored = repetitions.anchored_table()
    holds = repetitions.hold_table()
    fast = repetitions.fast_table()
    exercises = activities.exercises_table()
    penalties = activities.penalty_table()
    other_person = another_person.table()
    kind_tolerances = activities.tolerance_table()
    stability, _ = stability_table(chosen)
    speeds, per_method = speed_table(chosen, repeats=5)
    sizes = [1_000, 10_000, 100_000] + ([] if args.quick else [1_000_000])
    scaling_rows, scaling = [], []
    for n in sizes:
        Z = speed.smooth_trajectory(n)
        t, b = speed.median_time(3 if n <= 100_000 else 1, core.hcc.boundaries, Z)
        scaling.append((n, t))
        scaling_rows.append([f"{n:,}", f"{t:.3f}", f"{t / n * 1e6:.1f}", len(b)])
    scaling_text = speed.table(["rows (k = 8)", "seconds", "us / row", "boundaries"], scaling_rows)
    plots(f1, scaling, per_method)
    text = f"""# mocapseg benchmark

Produced by `make bench` (`bench/run.py`) in {time.perf_counter() - started:.0f} s on this machine
(2 cores). Tolerance: {TOLERANCE_FRAMES_AT_60} frames at 60 fps, one-to-one matching (`dev.evaluate.match`).

## Real human primitive labels

`bench/labels.py`: pick-and-place recordings of two people (nine of subject 1, six of subject 2) with
hand-made primitive labels (`bench/data/vmci_pick_and_place`, BSD-3-Clause), 60 Hz optical markers
turned into rotation-like features (back and hand orientations as quaternions, upper-arm and forearm
directions in the back's frame) and into the arm markers' positions. "Per person": each person's
pooled F1 and chance, and the worse of the two; "chosen on the other person": the settings in
brackets were chosen on the other person's recordings (leave one person out). "Leave one recording
out": the settings were chosen on the other fourteen recordings, for each recording in turn.

{real}

## Table 1 analog: semi-synthetic takes with known boundaries

Real poses of all four bundled skeletons joined by minimum-jerk submovements (`bench/synthetic.py`),
{len(synthetic.REGIMES)} regimes, seeds {", ".join(map(str, EVAL_SEEDS))} per regime. The baselines' parameters were
tuned on seeds {", ".join(map(str, TUNE_SEEDS))} (one value per method for all regimes, by mean F1); HCC has none;
HCC+'s constants were chosen on the same tuning seeds together with the real labels
(`bench/tune_hccplus.py`). The truth, as people label: the middle of each overlap or short hold, both
ends of a pause of {synthetic.PAUSE_S:g} s or more (and of a resting start or end that long). Chance: HCC+'s own cuts
circularly shifted within each take (mean of 20 draws).

{quality}

![F1 per method and regime](f1.png)

The regimes as generated (turns: the angle in pose space between consecutive movements):

{regimes}

## What each cue of HCC+ adds

HCC+ with one cue switched off at a time (`core.hccplus` constants set so the cue never fires), on
the real labels (rotation-like features, 1/6 s, pooled per person; the constants were chosen on
these labels, so `bench/tune_hccplus.py`'s leave-one-person-out figures are the honest ones for the
full method) and on the synthetic evaluation seeds.

{ablation}

## How HCC+'s constants were chosen

`bench/tune_hccplus.py`: a grid over `rest`, `pause` and the merge angle (`edge`, `dip` and `stop` fixed by
what they mean; `--wide` searches them too); of the points that meet the rule on the synthetic tuning
seeds, the one whose worse person scores best wins. Leave one person out: chosen on one person, scored
on the other:

{tuning_text}
## How the two people mark a pause

`bench/pauses.py`: every rest of 0.3 s or more between two movements of the pick-and-place recordings
(as HCC+ reads it: from where one movement ends to where the next starts), and whether the person's
labels mark it at both ends or once (rests they do not mark are left out); then, for each thing a rule
could read off the motion, the threshold that best tells the two apart on one person's rests, scored on
the other's, beside a rule that always gives the other person's more common answer; and HCC+'s F1 at
1/6 s per person for each pause length (`core.hccplus.PAUSE_S`: movements that far apart are cut at both
ends).

{marking}

## Repetitions, kinds and loops

`bench/repetitions.py`. **Semi-synthetic repeated work** (`repetitions.generate`), evaluation seeds
{seeds(repetitions.EVAL_SEEDS)} per regime (constants chosen on seeds {seeds(repetitions.TUNE_SEEDS)}): real poses of
every skeleton in `tests/data`, cycles of minimum-jerk movements repeated 3-30 times, the tempo drifting by
up to ±20 % over a bout and the amplitude by ±10 % per repetition, neighbouring movements overlapping
by up to 30 %, bouts separated by pauses or by a direct change of pattern, non-repeated movements
between them, noise. Truth: each repetition's start and the last one's end, and both ends of each
non-repeated movement. F1 at a quarter of the take's median repetition (0.1-1/3 s): strict, and
phase-free (each bout's cuts may move by one offset of up to half a repetition); "at 1/3 s" is
phase-free at 1/3 s; chance: the same cuts circularly shifted (strict, 20 draws); "count exact": the
share of bouts whose number of repetitions is found exactly; "one bout": the share whose repetitions are
found as one bout, numbered on rather than starting again. The other columns are each method's
phase-free F1 with its cuts read as repetition cuts; *periodicity*: the period from the
autocorrelation of the reduced trajectory, cuts one period apart at its slowest phase.

{repetitions.regimes_text()}

{repeated}

Which point of the cycle each repetition starts at, every regime pooled:

{phases}

How long a window HCC+ reads each part's tempo in (`core.tempo.WINDOW_S`; each window is filtered at
no less than 1.5 × its own tempo, each row at the highest cutoff of its windows), phase-free F1 on the
tuning seeds, and how many real takes (the labelled recordings and `tests/data`) a length filters above
3 Hz anywhere:

{windows}

A rhythm fast enough to raise the cutoff also keeps 80 % of its own velocity in the principal components
(`core.pca.FAST_SHARE`: adding those that each carry a quarter of it or more), and where the cutoff
changes the two filtered takes are cross-faded over `core.tempo.RAMP_S` (1 s); phase-free F1 on the
tuning seeds with one of them changed (no real take raises its cutoff, so none of them changes a real
take):

{fast}

How the rule for repetitions of varying content (a kind that comes back, `core.repetitions._anchored`)
was chosen: phase-free F1 (counts exact) per regime on the tuning seeds, without it, as shipped, and
with one constant changed at a time:

{anchored}

A bout that begins less than a repetition after a hold starts every repetition where the body leaves it
(`core.repetitions.HOLD_S`: a still stretch at least this long, and longer than any inside the bout):
strict F1 per regime on the tuning seeds, the worst strict and phase-free, and the worst strict F1 at
1/3 s of the repeated work built another way (below), which chose nothing:

{holds}

**Repeated work built another way** (`bench/periodic.py`, seeds {seeds(periodic.SEEDS)}; written after every
constant was chosen and never used to choose one): each cycle one periodic curve through a real pose
(a swing there and back, a circle at an even speed, a figure of eight, a random sum of harmonics, a stroke that rests
at its start for a quarter of each cycle), repeated 3-30 times with the period drifting by ±20 % and
the size by ±10 % a cycle (±40 % and ±30 % in the two uneven variants), bouts between holds and moves to
new poses. Scored as above; "at 1/3 s
strict" is strict F1 at 1/3 s.

{built_apart}

**Repetitions inside repetitions** (`core/nesting.py`, `bench/nested.py`, seeds {seeds(nested.SEEDS)}; built after
the rule, which has no constant of its own, so it chose nothing): slices of 4-12 saw strokes each, 3-12
slices a bout, a reach from a rest pose before each slice's strokes and the return after them. People cut a
slice; the default cuts the slices, a granularity finer than HCC+'s own ({nested.FINER:g}°) every stroke:

{nesting}

**A candidate engine read from the motion's recurrence** (`dev/recurrence.py`, `bench/recurrence.py`; not
shipped): from every primitive boundary, each next repetition starts where the way the body goes comes
back to the way it went there, while each repetition follows its neighbour's path (dynamic time warping
in a band); the chain covering most of the take first, without primitive kinds or a period; its constants
set by hand on the tuning seeds. Evaluation seeds and the other generator, beside the shipped engine, the
share of the exercise takes' frames inside bouts, and the bundled walks and jumps against their feet:

{candidate}

It leads on most of the generators' rows, the varying reaches above all, and trails on the exercise takes,
on strokes and on 12_01's phase: a rule that gains on one data set and loses on another is not shipped.

**Repetitions read from an activity's own period** (`core/periods.py`, `bench/periods.py`; shipped): an
activity the bouts of kinds leave mostly uncovered is compared with itself at every lag, and with its
left-right mirror (`core/mirror.py`, from the bones' names); where it comes back within
`core.periods.RETURN` of the unrelated distance and holds two periods, its repetitions are cut about a
period apart, each where the period after it is most like the one after the last start (at a primitive
boundary when one lies near).
Most exercise bouts hold two cycles of the pose or fewer: a twist, a toe touch or a knee raise alternates
sides, and each side is the mirror of the last. Per labelled bout (in sample: these chose `RETURN`), how far
its poses lie from their own mirrors and how near it comes back:

{period_bouts}

Out of sample, the pick-and-place activities (one task a recording; subject 2 does it in two like halves,
on the table and then on the shelf):

{period_places}

The share of the exercise takes' frames inside bouts, per exercise, with the mirror and without:

{period_cover}

`RETURN`, in sample on the exercises, out of sample on pick-and-place and the bundled walks and jumps:

{period_return}

**Gait cycles of real walks, and real jumps** (the walks and the forward jumps in `tests/data`): the truth
is where the left foot comes down, and for the jumps where both feet come down within
{repetitions.TOGETHER} s of each other, a run of jumps going on while the next lands within
{repetitions.RUN_GAP} s (forward kinematics of the BVH, `dev/kinematics.py`; the method never sees
positions); scored inside each run of cycles, phase-free, at a quarter of the median cycle.

{walks}

Where each repetition of the jumps starts: a foot is down within a fifth of its range above its lowest.

{ground}

Where each stride of the walks is cut: the cuts where a repetition starts (not the take's first frame), and how
many lie within a quarter of the median stride of one foot's contacts (the foot most of them are at), with the
walk as recorded and read from every {repetitions.TRIM_STEP}th frame of its first stride on (where a take begins
should not move its phase).

{strides}

**A real task repeated**: one person's pick-and-place recordings end to end (each joined to the next by a
{repetitions.BRIDGE}-frame move from its last pose to the next one's first), so each recording is one
repetition of a task of six labelled movements and the pauses between them, 8-11 s long; the truth is
where each recording's first labelled movement starts. F1 at 1/3 s; chance strict.

{task}

**Kinds against people**: the adjusted Rand index between `core.group`'s kinds of the labelled
segments and the labels' names, pooled over each person's takes and over both, beside k-means on each
segment's start pose, end pose and direction (standardised) given the true number of kinds: over every
labelled segment (`idle` among the labels: a hold wherever the arm stopped), and over the six movements
alone, `idle` left out, as an unseen person's six labels are scored.

{kinds_text}

How the kinds' two tolerances were chosen: ARI per person with the value as the library's
(`core.kinds.LIBRARY_TOLERANCE`, what `core.group` uses), and the worst regime's phase-free F1 on the
tuning seeds with it as a take's own (`core.kinds.TOLERANCE`, what a take's repetitions are read from):

{kinds_tuning}

How much of each take kinds across takes are read in (`core.pca.DETAIL_VARIANCE`: the take's filtered
poses on the fewest principal components reaching that share, then one space for all takes at the takes'
own 80 %), at the shipped tolerance; a take's own cuts and kinds never depend on it:

{kinds_detail}

## Activities against people (cmu_exercises)

Three exercise warm-ups of one person, labelled with which exercise is done when (bench/activities.py).
Bout boundaries one-to-one within 1 s; kinds over the three takes at once (Hamming after matching, ARI).
Every constant of `core.activities` was chosen on these takes.

{exercises}

The penalty (exercises in sample; pick-and-place, one task a recording, out of sample):

{penalties}

The kind tolerance:

{kind_tolerances}

The same takes as another person might do them (bench/another_person.py): all three changed one way,
labels alongside, scored as above, with the share of frames inside bouts of repetitions
(bench/periods.py). No constant was chosen on these rows:

{other_person}

## Real takes without labels

Every file in `tests/data/` (120 fps). Stability: F1 between the boundaries (in seconds, tolerance
1/6 s) of the take and of the same take resampled to 60 fps, or with Gaussian noise (sigma 0.005) added
to the quaternion features (mean over three noise draws, the same draws for every method).
The resampling is `scipy.signal.resample_poly` with the edges extended along a line
(`padtype="line"`): its default zero padding invents a fast movement at both ends of every take,
which the methods then cut (with it, 120 vs 60 fps F1 was HCC 0.926, HCC+ 0.905, curvature 0.967).

{stability}

## Table 2 analog: speed

Median of 5 runs on 6250 frames x 93 Euler channels of real CMU motion (six takes end to end).
The paper's times are Matlab on its own hardware, for reference only.

{speeds}

HCC alone on smooth 8-D trajectories (a low-passed random walk):

{scaling_text}

![time vs rows](time.png)
"""
    (HERE / "results.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
