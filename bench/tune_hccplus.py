"""How HCC+'s constants were chosen, and what that choice scores on a person it was not chosen on.

    .venvs/dev/bin/python bench/tune_hccplus.py          # also part of make bench (bench/results.md)
    .venvs/dev/bin/python bench/tune_hccplus.py --wide   # EDGE, DIP and STOP searched too

HCC+'s rest threshold (``core.hccplus.REST``), its pause (``PAUSE_S``) and
the default merge angle are chosen on two things at once: the real labels of
the two people in bench/data (bench/labels.py, rotation-like features) and
the synthetic tuning seeds (bench/synthetic.py, ``TUNE_SEEDS``, never scored).
Of the grid points that score at least ``FLOOR`` and at least every other
method of bench/run.py (each with the parameter it gets there) in every
synthetic regime, the one whose worst person scores best wins (pooled F1 at
1/6 s per person): labels alone would trade any regime away for a few
labelled cuts, and one person's habits for the other's.  When no point
qualifies, the one that falls short by least.  The script also runs the
looser rule, every regime at least ``FLOOR`` only, to show what the labels
alone would choose; the shipped constants follow the first rule.

Leave one person out: for each person, the grid point best on the other
person (with the tuning seeds) is scored on this one.  That is what the
choice is worth on a person it has not seen, the figure to expect on a new
person; leaving one recording out (the second view) lets a person's other
recordings choose for them, and says more than a new person will see.
``EDGE`` (a movement starts and ends at a tenth of its peak speed, the
usual motor-control convention), ``DIP`` and ``STOP`` are fixed by what they
mean: with them searched as well (``--wide``), one person's labels choose
values that fit how that person was labelled, and the other person scores
less.
"""

from __future__ import annotations

import argparse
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
#: what is chosen on data: how slow a rest is, how long a pause is, and the default granularity.  ``edge``
#: (a movement ends at a tenth of its peak, the motor-control convention), ``dip``, ``stop`` and
#: ``stops_per_slowing`` (one rest per slowing) are fixed
GRID = {
    "rest": (0.115, 0.145, 0.175),
    "edge": (0.1,),
    "pause": (0.35, 0.4, 0.45, 0.5, 0.55),
    "dip": (0.3,),
    "stop": (0.5,),
    "merge_angle": (30.0, 45.0, 60.0),
}
#: ``--wide``: the fixed constants searched too, to show what one person's labels do with that freedom
WIDE = {**GRID, "edge": (0.08, 0.1, 0.13, 0.16), "dip": (0.3, 0.4, 0.5), "stop": (0.5, 0.6, 0.7)}


def points(grid: dict[str, tuple[float, ...]] = GRID) -> list[dict[str, float]]:
    return [dict(zip(grid, values)) for values in itertools.product(*grid.values())]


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


def _label(point: dict[str, float]) -> str:
    return ", ".join(f"{k} {v:g}" for k, v in point.items())


def validate(recordings, cuts, short, worst, grid) -> list[str]:
    """Leave one person out and leave one recording out under one rule, and the shipped point, as lines."""
    tolerance = labels.TOLERANCES[0]
    people = labels.people(recordings)

    def f1(g: int, rows: list[int]) -> float:
        return labels.pooled([cuts[g][j] for j in rows], [recordings[j] for j in rows], tolerance)[2]

    def objective(g: int, groups: list[list[int]]) -> tuple[float, float]:
        """The worst group's F1 where the synthetic rule holds, below -1 by the shortfall where it does not; on
        ties (F1 counts matches, so points often tie) the better worst synthetic regime."""
        return (min(f1(g, rows) for rows in groups) if short[g] <= 0 else -1.0 - short[g]), worst[g]

    lines = ["| held-out person | chosen on | chosen point | F1 on the held-out person |", "|---|---|---|---:|"]
    held = {}
    for person, rows in people.items():
        others = [r for p, r in people.items() if p != person]
        best = max(range(len(grid)), key=lambda g: objective(g, others))
        held[person] = f1(best, rows)
        names = ", ".join(p for p in people if p != person)
        lines.append(f"| {person} | {names} | {_label(grid[best])} | {held[person]:.3f} |")
    lines += ["", f"- leave one person out: worst person **{min(held.values()):.3f}**"]
    everyone = list(range(len(recordings)))
    fold = []
    for i in everyone:
        best = max(range(len(grid)), key=lambda g: objective(g, [[j for j in everyone if j != i]]))
        fold.append(cuts[best][i])
    p, r, f, rate = labels.pooled(fold, recordings, tolerance)
    lines.append(f"- leave one recording out (the second view): precision {p:.3f} recall {r:.3f} F1 {f:.3f} "
                 f"({rate:.2f} boundaries/s)")  # fmt: skip
    best = max(range(len(grid)), key=lambda g: objective(g, list(people.values())))
    each = ", ".join(f"{person} {f1(best, rows):.3f}" for person, rows in people.items())
    lines.append(f"- chosen on both people: {_label(grid[best])}: in-sample F1 {each}; worst synthetic regime "
                 f"{worst[best]:.3f} ({-short[best]:+.3f} over the target in its tightest regime)")  # fmt: skip
    return lines


def report(wide: bool = False) -> str:
    """Both rules' validation, as Markdown."""
    recordings = labels.load()
    label_Z = [core.segment(labels.rotation_features(r.markers), labels.FPS).trajectory for r in recordings]
    takes = run.synthetic_takes(synthetic.TUNE_SEEDS)
    grid = points(WIDE if wide else GRID)
    cuts = [[cut(Z, labels.FPS, p) for Z in label_Z] for p in grid]
    out = []
    others = best_others(takes)
    for beat, rule in ((True, f"every regime at least {FLOOR} and at least every other method (the shipped rule)"),
                       (False, f"every regime at least {FLOOR} only")):  # fmt: skip
        targets = {r: max(FLOOR, others[r]) if beat else FLOOR for r in others}
        short, worst = np.array([shortfall(takes, p, targets) for p in grid]).T
        out += [f"**{rule}**", "", *validate(recordings, cuts, short, worst, grid), ""]
    return "\n".join(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--wide", action="store_true", help="also search edge, dip and stop (about 3 minutes)")
    print(report(ap.parse_args().wide))


if __name__ == "__main__":
    main()
