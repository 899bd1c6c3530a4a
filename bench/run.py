"""The benchmark behind the README's tables: quality like the paper's Table 1, speed like its Table 2.

    make bench        (or: .venvs/dev/bin/python bench/run.py [--quick])

Writes bench/results.md, bench/f1.png and bench/time.png, and prints the tables.

- Real human primitive labels (bench/labels.py): nine pick-and-place
  recordings, every method at its defaults and cross-validated, with the
  chance level beside it.
- Semi-synthetic takes with known boundaries (bench/synthetic.py), three
  regimes, evaluation seeds 0-4; every method's free parameter (and HCC+'s)
  was chosen on the separate tuning seeds 100-101.
- Real CMU takes without labels: boundaries per second and stability (the
  same take at 120 fps and resampled to 60 fps, and with small noise added).
- Speed: every method on the same 6250 CMU frames, and HCC from 10^3 to 10^6 rows.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import labels
import numpy as np
import ruptures
import speed
import synthetic
from scipy import signal

from mocapseg import core
from mocapseg.core import baselines, features
from mocapseg.dev import bvh, evaluate

HERE = Path(__file__).resolve().parent

EVAL_SEEDS = (0, 1, 2, 3, 4)
TUNE_SEEDS = (100, 101)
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
    "hcc": (lambda Z, fps, _: core.hcc.boundaries(Z), None),
    "hcc+": (lambda Z, fps, _: core.hccplus.boundaries(Z, fps), None),
    "velocity": (lambda Z, fps, p: baselines.velocity_boundaries(Z, p), (0.05, 0.1, 0.2, 0.3, 0.4, 0.5)),
    "curvature": (lambda Z, fps, p: baselines.curvature_boundaries(Z, fps, p), (1.5, 2, 3, 4, 6, 8, 12)),
    "kernelcpd": (kernel_cpd, (3, 10, 30, 100, 300, 1000)),
    "bottomup": (bottom_up, (10, 30, 100, 300, 1000, 3000)),
}


def reduce(X: np.ndarray, fps: float) -> np.ndarray:
    """Every method sees the same filtered, PCA-reduced trajectory."""
    return core.pca.reduce(core.lowpass.lowpass(X, fps, 3.0, 5), 0.8).Z


# --- synthetic quality --------------------------------------------------------------------------


def synthetic_takes(seeds) -> dict[tuple[str, int], tuple[np.ndarray, synthetic.Synthetic]]:
    out = {}
    for regime in synthetic.REGIMES:
        for seed in seeds:
            take = synthetic.generate(regime, seed)
            out[regime, seed] = (reduce(take.features, take.fps), take)
    return out


def scores(method: str, param, takes) -> dict[str, list[evaluate.Match]]:
    fn, _ = METHODS[method]
    out: dict[str, list[evaluate.Match]] = {}
    for (regime, _), (Z, take) in takes.items():
        found = fn(Z, take.fps, param)
        out.setdefault(regime, []).append(
            evaluate.match(found, take.truth, evaluate.frames_tolerance(take.fps, TOLERANCE_FRAMES_AT_60))
        )
    return out


def tune(tuning) -> dict[str, object]:
    chosen = {}
    for name, (_, grid) in METHODS.items():
        if grid is None:
            chosen[name] = None
            continue
        mean_f1 = {p: np.mean([m.f1 for ms in scores(name, p, tuning).values() for m in ms]) for p in grid}
        chosen[name] = max(mean_f1, key=mean_f1.get)
    return chosen


def quality_table(chosen, evaluation) -> tuple[str, dict[str, dict[str, float]]]:
    header = ["method", "parameter"] + [f"{r} P / R / F1" for r in synthetic.REGIMES] + ["mean F1"]
    rows, f1 = [], {}
    for name in METHODS:
        per = scores(name, chosen[name], evaluation)
        cells, f1[name] = [name, "-" if chosen[name] is None else str(chosen[name])], {}
        for regime in synthetic.REGIMES:
            ms = per[regime]
            p, r, f = (np.mean([getattr(m, k) for m in ms]) for k in ("precision", "recall", "f1"))
            f1[name][regime] = float(f)
            cells.append(f"{p:.2f} / {r:.2f} / **{f:.3f}**")
        cells.append(f"{np.mean(list(f1[name].values())):.3f}")
        rows.append(cells)
    return speed.table(header, rows), f1


def regime_table(takes) -> str:
    rows = []
    for regime in synthetic.REGIMES:
        ratios = [synthetic.speed_minimum_ratio(t.features, t.fps) for (r, _), (_, t) in takes.items() if r == regime]
        sizes = [(len(t.features), len(t.truth)) for (r, _), (_, t) in takes.items() if r == regime]
        rows.append([
            regime, f"{np.mean([s[0] for s in sizes]):.0f}", f"{np.mean([s[1] for s in sizes]):.0f}",
            f"{np.median(ratios):.2f}",
        ])  # fmt: skip
    for name in ("131_01", "131_02", "12_01", "01_01"):
        X, fps = real_take(name)
        rows.append([f"real walk {name}", len(X), "-", f"{synthetic.speed_minimum_ratio(X, fps):.2f}"])
    return speed.table(["take", "frames", "boundaries", "median speed minimum / mean speed"], rows)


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

    fig, ax = plt.subplots(figsize=(9, 4))
    names = list(f1)
    width = 0.8 / len(names)
    for i, name in enumerate(names):
        values = [f1[name][r] for r in synthetic.REGIMES]
        ax.bar(np.arange(3) + (i - len(names) / 2 + 0.5) * width, values, width, label=name)
    ax.set_xticks(range(3), synthetic.REGIMES)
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

`bench/labels.py`: nine pick-and-place recordings of one person with hand-made primitive labels
(`bench/data/vmci_pick_and_place`, BSD-3-Clause), 60 Hz optical markers turned into rotation-like
features (back and hand orientations as quaternions, upper-arm and forearm directions in the back's
frame) and into the arm markers' positions. "held-out fold": the settings in brackets were chosen on
the other eight recordings, for each recording in turn; the scores are of the recordings left out.

{real}

## Table 1 analog: semi-synthetic takes with known boundaries

Real CMU poses joined by minimum-jerk submovements (`bench/synthetic.py`), 60 fps, seeds
{", ".join(map(str, EVAL_SEEDS))} per regime. Parameters were tuned on seeds {", ".join(map(str, TUNE_SEEDS))}
(one value per method for all regimes, by mean F1); HCC has none, HCC+'s defaults were chosen on the same tuning seeds.

{quality}

![F1 per method and regime](f1.png)

The regimes, and the figure the issue asked to check (local minima of the speed of the reduced
trajectory with prominence at least 5 % of its mean, first and last half second left out):

{regimes}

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
