"""Repetitions read from the motion's recurrence: a candidate engine, measured beside the shipped one.

bench/recurrence.py prints its figures.  Not used by the add-on: it leads the
shipped repetition level (``core.repetitions``, which reads repeated patterns
of primitive kinds) on most of the generators' figures and trails on others
(docs/results.md, "A candidate engine read from the recurrence"), so it is
kept here for the work that goes on from it.

Neither the primitives' kinds nor a period take part.  From a primitive
boundary, the next repetition starts where the way the body goes comes back
to the way it went there (:func:`returns`: its poses a moment either side,
against as many about each later row), and so on from there; the chain is a
bout while each repetition follows the path of the one before it
(:func:`unlike`: both resampled and aligned by dynamic time warping in a
band, so a repetition may linger or stroke once where the last stroked three
times).  The chain that covers most of the take is taken first, then the
most of the rest: a bout's reaches, each holding a few strokes, cover more
than a run of strokes inside one reach, so the unit people label wins over
the finer one.  Every repetition starts at a primitive boundary's point of
its cycle, where the chain began.

Its constants were set by hand on the repeated-work generator's tuning seeds
(bench/repetitions.py); bench/recurrence.py scores it on the evaluation
seeds, the other generator, the bundled walks and jumps and the exercise
takes.
"""

from __future__ import annotations

import numpy as np

#: the trajectory is compared with itself at this rate (Hz): the filtered motion holds nothing much faster
RATE_HZ = 30.0
#: the longest repetition looked for (seconds): a task of 12 s
MAX_PERIOD_S = 12.0
#: the way is compared over this long either side of a row (seconds)
TRACE_S = 0.05
#: a way comes back where its trace lies within this share of how far it went from it since
RETURN = 0.3
#: a repetition follows its neighbour's path when their aligned distance is within this share of twice their
#: spread (what two unrelated poses of them lie apart)
ALIKE = 0.2
#: moments a repetition's path is sampled at, to compare it with its neighbour ...
POINTS = 16
#: ... aligned within this many moments of each other: a repetition may linger, not hold a pause the other lacks
BAND = 3
#: the fewest repetitions a bout holds
MIN_REPEATS = 2
#: a repetition's start moves onto the nearest primitive boundary within this share of its length
SNAP = 0.25


def step(fps: float) -> int:
    """Rows of the take between two rows compared."""
    return max(1, round(fps / RATE_HZ))


def unlike(Y: np.ndarray, a: int, b: int, c: int, points: int = POINTS) -> float:
    """How unlike the path ``[a, b)`` of ``Y`` is to ``[b, c)``: each resampled to ``points`` moments and aligned
    by dynamic time warping within :data:`BAND`, the mean squared distance along the alignment over twice the
    spread of both (0: one path; 1: no more alike than unrelated poses of them)."""
    if b <= a or c <= b:
        return np.inf
    P, Q = (Y[np.linspace(x, y, points).round().astype(int)] for x, y in ((a, b), (b, c)))
    both = np.vstack([P, Q])
    spread = float(((both - both.mean(axis=0)) ** 2).sum(axis=1).mean())
    if spread <= 0:
        return np.inf
    C = ((P[:, None, :] - Q[None, :, :]) ** 2).sum(axis=2)
    D = np.full((points + 1, points + 1), np.inf)
    N = np.zeros((points + 1, points + 1))
    D[0, 0] = 0.0
    for i in range(1, points + 1):
        for j in range(max(1, i - BAND), min(points, i + BAND) + 1):
            k = min((D[i - 1, j - 1], 0), (D[i - 1, j], 1), (D[i, j - 1], 2))[1]
            pi, pj = ((i - 1, j - 1), (i - 1, j), (i, j - 1))[k]
            D[i, j] = C[i - 1, j - 1] + D[pi, pj]
            N[i, j] = N[pi, pj] + 1
    return float(D[points, points] / N[points, points]) / (2 * spread)


def returns(Y: np.ndarray, at: int, h: int, longest: int) -> int | None:
    """The first row after ``at`` where the way the body goes comes back to the way it went at ``at`` (rows
    ``at - h .. at + h`` against as many about that row): the first local minimum of that distance within
    :data:`RETURN` of the farthest the way went before it; None when it never does within ``longest`` rows."""
    n = len(Y)
    hi = min(n - 1 - h, at + longest)
    lo = at + max(2, h)
    if hi <= lo or at - h < 0:
        return None
    u = np.arange(lo, hi + 1)
    cost = np.zeros(len(u))
    for j in range(-h, h + 1):
        cost += ((Y[u + j] - Y[at + j]) ** 2).sum(axis=1)
    far = np.maximum.accumulate(cost)
    inner = np.r_[False, (cost[1:-1] <= cost[:-2]) & (cost[1:-1] <= cost[2:]), False]
    ok = np.flatnonzero(inner & (cost <= RETURN * RETURN * far))
    return int(u[ok[0]]) if ok.size else None


def chain(Y: np.ndarray, at: int, h: int, longest: int, free: np.ndarray) -> list[int]:
    """The repetitions that start at ``at`` and go on, each next one where the way comes back (:func:`returns`),
    while each follows the path of the one before (:func:`unlike`) in rows no other bout holds: the starts and,
    last, where the last one ends; empty when fewer than :data:`MIN_REPEATS` follow one another."""
    starts = [at]
    while True:
        u = returns(Y, starts[-1], h, longest)
        if u is None or not free[starts[-1] : u].all():
            break
        if len(starts) >= 2 and unlike(Y, starts[-2], starts[-1], u) > ALIKE:
            break
        starts.append(u)
    return starts if len(starts) > MIN_REPEATS else []


def _choose(chains: dict[int, list[int]], strength: dict[int, float]) -> list[int]:
    """The chain to take: of those covering within half a repetition of the most rows, the one starting at the
    strongest boundary (where the body most plainly leaves what it did before: a bout of strokes from rest
    starts at the rest, not at its first turn), when :data:`PHASE` says so; else the one covering most."""
    made = [c for c in chains.values() if c]
    if not made:
        return []
    cover = max(c[-1] - c[0] for c in made)
    if PHASE != "strongest":
        return max(made, key=lambda c: c[-1] - c[0])
    near = [c for c in made if c[-1] - c[0] >= cover - float(np.median(np.diff(c))) / 2]
    return max(near, key=lambda c: (strength.get(c[0], 0.0), c[-1] - c[0]))


PHASE = "strongest"


def bouts(Y: np.ndarray, fps: float, seeds: np.ndarray, strengths: np.ndarray | None = None) -> list[list[int]]:
    """The bouts of a take (``Y``: its filtered, reduced rows at ``fps``), each the rows where its repetitions
    start and, last, where the last one ends, from ``seeds`` (rows: the primitive boundaries, as strong as
    ``strengths``), in take order: the chain (:func:`chain`) that covers most rows first (:func:`_choose`),
    then the most of the rest."""
    g = step(fps)
    S = np.asarray(Y, dtype=float)[::g]
    n = len(S)
    longest = round(MAX_PERIOD_S * fps / g)
    h = max(1, round(TRACE_S * fps / g))
    free = np.ones(n, dtype=bool)
    out = []
    power = np.zeros(len(seeds)) if strengths is None else np.asarray(strengths, dtype=float)
    strength: dict[int, float] = {}
    for r, p in zip(np.asarray(seeds).tolist(), power.tolist(), strict=True):
        at_r = min(round(r / g), n - 1)
        strength[at_r] = max(strength.get(at_r, 0.0), p)
    at = sorted(strength)
    chains = {r: chain(S, r, h, longest, free) for r in at}  # made again only when a bout taken cuts into it
    while True:
        best = _choose(chains, strength)
        if not best:
            return sorted(out)
        free[best[0] : best[-1]] = False
        out.append([min(r * g, len(Y) - 1) for r in best])
        for r, c in list(chains.items()):
            if not free[r]:
                del chains[r]
            elif c and not free[c[0] : c[-1]].all():
                chains[r] = chain(S, r, h, longest, free)


def cuts(seg, R: np.ndarray | None = None) -> tuple[np.ndarray, list[tuple[int, int, int]]]:
    """The repetition level of a segmented take (a :class:`core.Segmentation` at the primitive level) from its
    recurrence, read in ``R`` (default its detail): the cuts (rows) and every bout as (first row, last row,
    repetitions); each start moved onto the nearest primitive boundary within :data:`SNAP` of its repetition,
    and outside bouts the rests (primitive boundaries of 90 degrees or more) kept, as the shipped level keeps
    them."""
    rows = np.array([0, *seg.boundaries.tolist(), seg.frames - 1], dtype=np.int64)
    marks: set[int] = set()
    inside = np.zeros(seg.frames, dtype=bool)
    spans = []
    power = np.array([180.0, *seg.strengths.tolist()])  # the take's first row: as strong as its longest rest
    for rep in bouts(seg.detail if R is None else R, seg.fps, rows[:-1], power):
        lengths = np.diff(rep)
        placed = sorted({_snap(rows, r, SNAP * float(lengths[min(k, len(lengths) - 1)])) for k, r in enumerate(rep)})
        if len(placed) - 1 < MIN_REPEATS:
            continue
        marks |= set(placed)
        inside[placed[0] + 1 : placed[-1]] = True
        spans.append((placed[0], placed[-1], len(placed) - 1))
    pairs = zip(seg.boundaries.tolist(), seg.strengths.tolist(), strict=True)
    rests = [int(r) for r, s in pairs if s >= 90 and not inside[r]]
    return np.array(sorted((marks | set(rests)) - {0, seg.frames - 1}), dtype=np.int64), spans


def _snap(rows: np.ndarray, r: int, within: float) -> int:
    """``r`` moved onto the nearest of ``rows`` when one lies within ``within`` rows."""
    j = int(np.argmin(np.abs(rows - r)))
    return int(rows[j]) if abs(int(rows[j]) - r) <= within else int(r)
