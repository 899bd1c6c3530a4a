"""Repetitions inside repetitions: slices of many saw strokes, scored at both scales, never used to choose a constant.

    .venvs/dev/bin/python bench/nested.py        # prints the table (part of make bench)

Each bout cuts 3-12 slices: a reach from a rest pose to where the knife
starts (0.4-0.8 s), 4-12 strokes there and back across it (0.2-0.4 s a
movement, the two halves of one stroke of one tempo), and the return;
between two slices a hold at the rest pose of 0-0.3 s, and each slice's
strokes start a little further along (a tenth of a stroke's reach), as
the knife moves along a loaf.  Real poses of every skeleton in
``tests/data``; bouts separated by holds of 0.3-1.5 s, and three times in
ten by a move to a new pose.  Built after the nesting rule
(:mod:`core.nesting`), which has no constant of its own: it reads
:data:`core.repetitions.DURATION` and :data:`core.kinds.TOLERANCE`.

Two truths: every slice's start (the reach) and the last one's end, the
unit people label; and every stroke's start and each slice's last stroke's
end, with the first truth's cuts (the reaches and returns are movements of
their own at that scale); both hold both ends of every move between bouts.
The slices are scored at the default granularity, the strokes at a finer
one (:data:`FINER`), as bench/repetitions.py scores: F1 at a quarter of the
median repetition (0.1-1/3 s), strictly and phase-free, with the chance
level (the same cuts circularly shifted).
"""

from __future__ import annotations

import numpy as np
import repetitions
import synthetic

from mocapseg import core
from mocapseg.dev import evaluate

SEEDS = tuple(range(2000, 2006))
HOLD = (0.3, 1.5)  #: seconds of rest between bouts
#: the granularity the strokes are read at: any finer than HCC+'s own (30 degrees) reads nested repetitions finely
FINER = 25.0


def generate(seed: int, seconds: float = 120.0) -> tuple[repetitions.RepeatedTake, repetitions.RepeatedTake]:
    """One take (see the module's docstring), with its slices' truth and its strokes' truth."""
    rng = np.random.default_rng(seed)
    skeleton = list(synthetic.SKELETONS)[seed % len(synthetic.SKELETONS)]
    pool = synthetic.pose_pool(skeleton)
    typical = synthetic._typical_step(pool)
    fps = 60.0
    moves = repetitions._Moves()
    first = rest = pool[rng.integers(len(pool))]
    t = rng.uniform(*HOLD) * fps
    slices: list[float] = []
    strokes: list[float] = []
    slice_bouts: list[repetitions.Bout] = []
    stroke_bouts: list[repetitions.Bout] = []

    def move(a: np.ndarray, b: np.ndarray, d: float) -> None:
        nonlocal t
        moves.add(t, d, b - a, repetitions._perpendicular(rng, b - a, 0.1 * typical), 0 * a)
        t += d

    while t < seconds * fps:
        if rng.uniform() < 0.3:  # a move to a new rest pose, between holds
            target, _ = synthetic._next_pose(rng, pool, rest, None, (0.0, 180.0))
            slices.append(t)
            move(rest, target, rng.uniform(0.5, 1.2) * fps)
            slices.append(t)
            rest = target
            t += rng.uniform(*HOLD) * fps
            continue
        start_pose, _ = synthetic._next_pose(rng, pool, rest, None, (0.0, 180.0))
        across = repetitions._perpendicular(rng, start_pose - rest, 0.6 * typical)
        along = repetitions._perpendicular(rng, across, 0.06 * typical)
        reach, stroke = rng.uniform(0.4, 0.8) * fps, rng.uniform(0.2, 0.4) * fps
        count = int(rng.integers(3, 13))
        begin = t
        for k in range(count):
            here = start_pose + k * along
            slices.append(t)
            move(rest, here, reach * rng.uniform(0.9, 1.1))
            first_stroke = t
            n = int(rng.integers(4, 13))
            for _ in range(n):
                strokes.append(t)
                d = stroke * rng.uniform(0.9, 1.1)
                move(here, here + across, d)
                move(here + across, here, d)
            strokes.append(t)
            stroke_bouts.append(repetitions.Bout(first_stroke, t, n, (t - first_stroke) / n))
            move(here, rest, reach * rng.uniform(0.9, 1.1))
            if k + 1 < count:
                t += rng.uniform(0.0, 0.3) * fps
        slices.append(t)
        slice_bouts.append(repetitions.Bout(begin, t, count, (t - begin) / count))
        t += rng.uniform(*HOLD) * fps
    n = int(np.ceil(t + rng.uniform(*HOLD) * fps))
    X = moves.trajectory(first, n) + rng.normal(scale=0.002, size=(n, len(first)))

    def take(truth: list[float], bouts: list[repetitions.Bout]) -> repetitions.RepeatedTake:
        rows = np.unique(np.round(truth).astype(np.int64))
        return repetitions.RepeatedTake(X, fps, rows[(rows > 0) & (rows < n - 1)], tuple(bouts), skeleton)

    # at the finer scale the reaches, returns and moves between bouts are movements of their own
    return take(slices, slice_bouts), take(strokes + slices, stroke_bouts)


def scores(pairs: list[tuple[core.Segmentation, repetitions.RepeatedTake]]) -> dict[str, float]:
    """Pooled strict and phase-free F1 at the quarter-repetition tolerance, chance, and the shares of bouts
    counted exactly and found as one bout."""
    hits = {"strict": [0.0, 0, 0], "free": [0.0, 0, 0], "chance": [0.0, 0, 0]}
    exact: list[bool] = []
    whole: list[bool] = []
    rng = np.random.default_rng(0)
    for seg, take in pairs:
        found, tol, n = seg.boundaries, repetitions.tolerance(take), len(take.features)
        for _ in range(repetitions.CHANCE_DRAWS):
            m = evaluate.match((found + rng.integers(n)) % n, take.truth, tol)
            for i, v in enumerate((m.matched, m.predicted, m.reference)):
                hits["chance"][i] += v / repetitions.CHANCE_DRAWS
        for key, pred in (("strict", found), ("free", repetitions.phase_free(found, take, tol))):
            m = evaluate.match(pred, take.truth, tol)
            for i, v in enumerate((m.matched, m.predicted, m.reference)):
                hits[key][i] += v
        exact += repetitions.counts_exact(seg, take)
        whole += repetitions.one_bout(seg, take)
    out = {k: 2 * tp / (p + r) if p + r else 1.0 for k, (tp, p, r) in hits.items()}
    return {**out, "exact": float(np.mean(exact)), "one bout": float(np.mean(whole))}


def table(seeds: tuple[int, ...] = SEEDS) -> str:
    """The slices and the strokes, each at the default granularity and at :data:`FINER`, and the slices without
    the nesting rule (what the repetition level gave before it)."""
    takes = [generate(s) for s in seeds]
    segs = [core.segment(sliced.features, sliced.fps, level="repetition") for sliced, _ in takes]
    finer = [seg.at(merge_angle=FINER) for seg in segs]
    with repetitions.constants(core.nesting, coarser=lambda found, *args: found):
        plain = [core.segment(sliced.features, sliced.fps, level="repetition") for sliced, _ in takes]
    sliced = [s for s, _ in takes]
    stroked = [s for _, s in takes]
    rows = ["| truth | granularity | strict | phase-free | chance | count exact | one bout |",
            "|---|---|---:|---:|---:|---:|---:|"]  # fmt: skip
    for truth, what, pairs in (
        ("slices", "default (shipped)", zip(segs, sliced, strict=True)),
        ("slices", "default, without the nesting rule", zip(plain, sliced, strict=True)),
        ("strokes", f"{FINER:g} degrees (finer)", zip(finer, stroked, strict=True)),
        ("strokes", "default", zip(segs, stroked, strict=True)),
    ):
        got = scores(list(pairs))
        rows.append(f"| {truth} | {what} | {got['strict']:.3f} | {got['free']:.3f} | {got['chance']:.3f} | "
                    f"{got['exact']:.2f} | {got['one bout']:.2f} |")  # fmt: skip
    return "\n".join(rows)


if __name__ == "__main__":
    print(table())
