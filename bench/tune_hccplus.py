"""How HCC+'s constants were chosen, and what that choice scores on data it did not see.

    .venvs/dev/bin/python bench/tune_hccplus.py     # also part of make bench (bench/results.md)

The constants (``core.hccplus``: REST, HOLD_S, STILL_S, DIP, GAP_S, and the
default merge angle) are chosen on two things at once: the real labels
(bench/labels.py, rotation-like features) and the synthetic tuning seeds
(bench/synthetic.py, ``TUNE_SEEDS``, never scored).  Of the grid points that
score at least ``FLOOR`` and at least every other method of bench/run.py (each
with the parameter it gets there) in every synthetic regime, the one with the
best pooled F1 on the labelled recordings wins (all at 1/6 s): labels alone
would trade any regime away for a few labelled cuts.  When no point
qualifies, the one that falls short by least.  The script also runs the looser
rule, every regime at least ``FLOOR`` only, to show what the labels alone
would choose; the shipped constants follow the first rule.

Nested cross-validation: for each recording in turn, the grid point best on
the other eight (with the tuning seeds) is scored on the one left out; the
pooled held-out F1 is what the choice is worth on a new recording.  The
shipped constants are the grid point best on all nine.
"""

from __future__ import annotations

import itertools

import labels
import numpy as np
import run
import synthetic

from mocapseg import core
from mocapseg.core import hccplus
from mocapseg.core.settings import threshold
from mocapseg.dev import evaluate

#: the lowest F1 a grid point may score in any synthetic regime
FLOOR = 0.90
GRID = {
    "rest": (0.115, 0.13, 0.145),
    "hold": (0.55, 0.6, 0.65, 0.7),
    "still": (0.4, 0.45, 0.5),
    "dip": (0.25, 0.3, 0.35, 0.4),
    "gap": (0.05, 0.1),
    "merge_angle": (30.0, 45.0, 60.0, 90.0),
}


def points() -> list[dict[str, float]]:
    return [dict(zip(GRID, values)) for values in itertools.product(*GRID.values())]


#: HCC+'s levels per (trajectory, constants): the grid points that differ only in merge angle share them
_LEVELS: dict[tuple[int, tuple], np.ndarray] = {}


def cut(Z: np.ndarray, fps: float, point: dict[str, float]) -> np.ndarray:
    constants = tuple((k, v) for k, v in point.items() if k != "merge_angle")
    key = (id(Z), constants)  # the trajectories live as long as the run
    if key not in _LEVELS:
        _LEVELS[key] = hccplus.levels(Z, fps, **dict(constants))
    return np.flatnonzero(_LEVELS[key] > threshold(point["merge_angle"]))


def best_others(takes) -> dict[str, float]:
    """Per regime: the best mean F1 of every other method of bench/run.py, each with its tuned parameter."""
    chosen = run.tune(takes)
    best = dict.fromkeys((r.name for r in synthetic.REGIMES), 0.0)
    for name in run.METHODS:
        if name != "hcc+":
            for regime, matches in run.scores(name, chosen[name], takes).items():
                best[regime] = max(best[regime], float(np.mean([m.f1 for m, _ in matches])))
    return best


def shortfall(takes, point, targets: dict[str, float]) -> tuple[float, float]:
    """How far the point's mean F1 falls below the target in its worst regime (<= 0: none), and that F1."""
    per: dict[str, list[float]] = {}
    for Z, take in takes:
        found = cut(Z, take.fps, point)
        per.setdefault(take.regime, []).append(evaluate.match(found, take.truth, run.tolerance(take)).f1)
    gaps = {r: targets[r] - np.mean(v) for r, v in per.items()}
    return max(gaps.values()), min(np.mean(v) for v in per.values())


def nested(recordings, cuts, short, worst, grid) -> list[str]:
    """The nested cross-validation under one rule, and the grid point best on all recordings, as lines."""
    tolerance = labels.TOLERANCES[0]

    def objective(g: int, train: list[int]) -> float:
        f1 = labels.pooled([cuts[g][j] for j in train], [recordings[j] for j in train], tolerance)[2]
        return f1 if short[g] <= 0 else -1.0 - short[g]

    held, chosen = [], []
    everyone = list(range(len(recordings)))
    for i in everyone:
        train = [j for j in everyone if j != i]
        best = max(range(len(grid)), key=lambda g: objective(g, train))
        held.append(cuts[best][i])
        chosen.append(best)
    p, r, f, rate = labels.pooled(held, recordings, tolerance)
    lines = [f"- nested leave-one-recording-out, rotation-like, 1/6 s: precision {p:.3f} recall {r:.3f} "
             f"**F1 {f:.3f}** ({rate:.2f} boundaries/s)"]  # fmt: skip
    for g in sorted(set(chosen)):
        lines.append(f"  - chosen in {chosen.count(g)} folds: {grid[g]} (worst synthetic regime {worst[g]:.3f}, "
                     f"{-short[g]:+.3f} over the target in its tightest regime)")  # fmt: skip
    best = max(range(len(grid)), key=lambda g: objective(g, everyone))
    f_all = labels.pooled(cuts[best], recordings, tolerance)[2]
    lines.append(f"- on all nine: {grid[best]}: labels F1 {f_all:.3f}, worst synthetic regime {worst[best]:.3f}")
    return lines


def report() -> str:
    """Both rules' nested cross-validation, as Markdown."""
    recordings = labels.load()
    label_Z = [core.segment(labels.rotation_features(r.markers), labels.FPS).trajectory for r in recordings]
    takes = run.synthetic_takes(synthetic.TUNE_SEEDS)
    grid = points()
    cuts = [[cut(Z, labels.FPS, p) for Z in label_Z] for p in grid]
    out = []
    others = best_others(takes)
    for beat, rule in ((True, f"every regime at least {FLOOR} and at least every other method (the shipped rule)"),
                       (False, f"every regime at least {FLOOR} only")):  # fmt: skip
        targets = {r: max(FLOOR, others[r]) if beat else FLOOR for r in others}
        short, worst = np.array([shortfall(takes, p, targets) for p in grid]).T
        out += [f"**{rule}**", "", *nested(recordings, cuts, short, worst, grid), ""]
    return "\n".join(out)


def main() -> None:
    print(report())


if __name__ == "__main__":
    main()
