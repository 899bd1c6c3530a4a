"""The candidate repetition engine read from the motion's recurrence (dev/recurrence.py) beside the shipped one.

    .venvs/dev/bin/python bench/recurrence.py      # prints the table (part of make bench)

Both are scored as bench/repetitions.py and bench/periodic.py score the
shipped one: F1 at a quarter repetition, strict and phase-free, on the
repeated-work generator's evaluation seeds (the candidate's constants were
set on its tuning seeds) and on the other generator (which chose neither);
and on the exercise takes of ``cmu_exercises`` the share of frames inside
bouts of repetitions (every labelled frame is inside one).
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor

import numpy as np
import periodic
import repetitions

from mocapseg import core
from mocapseg.dev import amc, recurrence

ENGINES = ("hcc+ repetitions", "recurrence")


def _regime(name: str) -> tuple[str, list[dict[str, float]]]:
    if name.startswith("other generator: "):
        variant = next(v for v in periodic.VARIANTS if v.name == name.removeprefix("other generator: "))
        takes = [periodic.generate(variant, s) for s in periodic.SEEDS]
    else:
        takes = [repetitions.generate(repetitions.BY_NAME[name], s) for s in repetitions.EVAL_SEEDS]
    return name, [repetitions.score(engine, takes) for engine in ENGINES]


def coverage() -> list[float]:
    """Per engine: the share of the exercise takes' frames inside bouts of repetitions."""
    inside = np.zeros(len(ENGINES))
    total = 0
    for take in amc.load():
        X = take.features()
        seg = core.segment(X, take.fps, heading=repetitions.ROOT, mirror=take.mirror())
        total += len(X)
        shipped = seg.at(level="repetition")
        inside[0] += sum(b - a for (a, b), bout in zip(shipped.segments, shipped.bouts.tolist(), strict=True)
                         if bout >= 0)  # fmt: skip
        inside[1] += sum(b - a for a, b, _ in recurrence.cuts(seg)[1])
    return (inside / total).tolist()


def gait() -> list[tuple[str, int, list[float], list[int]]]:
    """Per bundled walk and take of jumps: its cycles (from the feet, bench/repetitions.py), and per engine
    the phase-free F1 against the cycle starts and the repetitions found."""
    takes = [(n, X, fps, [t]) for n, (X, fps, t) in ((n, repetitions.gait(n)) for n in repetitions.WALKS)]
    takes += [(n, *repetitions.jumps(n)) for n in repetitions.JUMPS]
    out = []
    for name, X, fps, runs in takes:
        period = float(np.median(np.concatenate([np.diff(r) for r in runs])))
        seg = core.segment(X, fps, heading=repetitions.ROOT, mirror=repetitions.mirror_of(name))
        shipped = seg.at(level="repetition")
        found, bouts = recurrence.cuts(seg)
        f1 = [repetitions._cycles_f1(c, fps, runs, period) for c in (shipped.boundaries, found)]
        out.append((name, sum(len(r) - 1 for r in runs), f1, [shipped.repetition_count, sum(n for *_, n in bouts)]))
    return out


def table() -> str:
    names = [r.name for r in (*repetitions.REGIMES, *repetitions.LATER)]
    names += [f"other generator: {v.name}" for v in periodic.VARIANTS]
    with ProcessPoolExecutor(2) as pool:
        rows = list(pool.map(_regime, names))
        covered = pool.submit(coverage).result()
        walks = pool.submit(gait).result()
    out = ["| data | shipped strict | shipped phase-free | recurrence strict | recurrence phase-free | chance |",
           "|---|---:|---:|---:|---:|---:|"]  # fmt: skip
    for name, (ours, theirs) in rows:
        out.append(f"| {name} | {ours['strict']:.3f} | {ours['free']:.3f} | {theirs['strict']:.3f} | "
                   f"{theirs['free']:.3f} | {ours['chance']:.3f} |")  # fmt: skip
    worst = [min(r[i]["free"] for n, r in rows if not n.startswith("other")) for i in range(2)]
    out.append(f"| worst regime of the generator | | {worst[0]:.3f} | | {worst[1]:.3f} | |")
    out.append(f"| cmu_exercises: share of frames inside bouts | | {covered[0]:.3f} | | {covered[1]:.3f} | |")
    for name, cycles, f1, found in walks:
        out.append(f"| {name}, {cycles} cycles from the feet: phase-free F1 (repetitions found) | | {f1[0]:.3f} "
                   f"({found[0]}) | | {f1[1]:.3f} ({found[1]}) | |")  # fmt: skip
    return "\n".join(out)


if __name__ == "__main__":
    print(table())
