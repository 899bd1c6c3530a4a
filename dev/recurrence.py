"""Repetitions read from the motion's recurrence: a candidate engine, measured beside the shipped one.

bench/recurrence.py prints its figures.

Not used by the add-on: on the benches it trails the shipped repetition level
(``core.repetitions``, which reads repeated patterns of primitive kinds), so it
is kept here, with its figures, for the work that goes on from it.

A take repeats itself at lag ``L`` from row ``t`` when the stretch
``[t, t + L)`` and the one after it, ``[t + L, t + 2L)``, follow one path:
their mean squared distance row by row, over twice the spread of the poses
in both (what two unrelated poses of the stretch lie apart), is near 0
(:func:`unlikeness`; 1: no more alike than any two poses of it).  This is
the self-similarity of the trajectory at every lag, read in windows a
period long, so a bout of two repetitions is seen as well as one of thirty,
and a tempo that drifts is followed (RepNet reads periodicity in video this
way; Motion Graphs find loops by pose distance).  Neither the primitives
nor their kinds take part: a twist cut into one primitive or three repeats
all the same.

The row that repeats best is taken first, its period the shortest lag
that repeats there (a local minimum within :data:`ALIKE`, as YIN reads a
pitch, so a cycle is not read as two).  Each next repetition starts at the
first row, about a period on, where the way the body goes comes back to the
way it went at the last start (a quarter period either side), and the bout
grows both ways while each repetition follows its neighbour's path, aligned
by dynamic time warping within a band (:func:`_alike`).  Then it starts
again from where its motion begins (:func:`_onset`), so every repetition
starts at that point of its cycle: where the body leaves what it did before.

Its constants were set by hand on the repeated-work generator's tuning seeds
(bench/repetitions.py); bench/recurrence.py scores it on the evaluation seeds,
the other generator and the exercise takes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: the trajectory is compared with itself at this rate (Hz): the filtered motion holds nothing faster than
#: a few hertz, and the cost falls with its square
RATE_HZ = 30.0
#: the shortest and longest period looked for (seconds): 4 beats a second to a task of 12 s
MIN_PERIOD_S = 0.25
MAX_PERIOD_S = 12.0
#: a stretch repeats when its unlikeness to the next is at most this (0: the same path, 1: unrelated poses)
ALIKE = 0.2
#: each repetition lasts within this factor of the one before it: the tempo may drift, and what a repetition
#: holds vary (a reach that strokes once or three times)
DRIFT = 1.5
#: moments a repetition's path is sampled at, to compare it with its neighbour
POINTS = 16
DEBUG = False
#: ... aligned within this many moments of each other: a repetition may linger, not hold a pause the other lacks
BAND = 3
#: the fewest repetitions a bout holds
MIN_REPEATS = 2


@dataclass(frozen=True)
class Bout:
    """One bout: the rows where each repetition starts, and where the last ends."""

    starts: np.ndarray
    end: int


def step(fps: float) -> int:
    """Rows of the take between two rows compared."""
    return max(1, round(fps / RATE_HZ))


def unlikeness(Y: np.ndarray, lags: np.ndarray) -> np.ndarray:
    """``U[i, t]``: how unlike the stretch ``[t, t + L)`` of ``Y`` is to ``[t + L, t + 2L)`` (``L = lags[i]``,
    rows of ``Y``), inf where the take ends first: their mean squared distance over twice the spread of both,
    the two taken about one straight line through both (a posture that drifts under the work does not part
    two repetitions, and a straight movement does not repeat)."""
    n, d = Y.shape
    Y = Y - Y.mean(axis=0)
    u = np.arange(n, dtype=float)
    c = np.vstack([np.zeros((1, d)), np.cumsum(Y, axis=0)])
    cu = np.vstack([np.zeros((1, d)), np.cumsum(u[:, None] * Y, axis=0)])
    c2 = np.concatenate([[0.0], np.cumsum((Y * Y).sum(axis=1))])
    U = np.full((len(lags), n), np.inf)
    for i, L in enumerate(lags.tolist()):
        m = n - 2 * L + 1
        if m <= 0:
            continue
        e = np.concatenate([[0.0], np.cumsum(((Y[L:] - Y[:-L]) ** 2).sum(axis=1))])
        t = np.arange(m)
        w = 2 * L
        s1, s2 = c[t + L] - c[t], c[t + w] - c[t + L]
        mean = (s1 + s2) / w
        mid = t + (w - 1) / 2.0
        var_u = (w * w - 1) / 12.0
        slope = ((cu[t + w] - cu[t]) / w - mid[:, None] * mean) / var_u  # the line's slope, per column
        b2 = (slope * slope).sum(axis=1)
        # about the line, each row of the later stretch lies L * slope further: d_u + L * slope
        near = (e[t + L] - e[t]) / L + 2 * L * (slope * (s1 - s2)).sum(axis=1) / L + L * L * b2
        spread = (c2[t + w] - c2[t]) / w - (mean * mean).sum(axis=1) - b2 * var_u
        U[i, :m] = np.where(spread > 1e-12, near / np.maximum(2 * spread, 1e-300), np.inf)
    return U


def _period(u: np.ndarray) -> int:
    """The index of the lag a column ``u`` of :func:`unlikeness` repeats at: the shortest local minimum
    within :data:`ALIKE`, as YIN reads a pitch, so a cycle is not read as two (or its best lag)."""
    inner = np.r_[True, u[1:] <= u[:-1]] & np.r_[u[:-1] <= u[1:], True]
    ok = np.flatnonzero(inner & (u <= ALIKE))
    return int(ok[0]) if ok.size else int(np.argmin(u))


def _trace(Y: np.ndarray, at: int, period: int) -> np.ndarray:
    """The stretch of ``Y`` a quarter ``period`` either side of row ``at`` (edges repeated)."""
    h = max(1, period // 4)
    idx = np.clip(np.arange(at - h, at + h + 1), 0, len(Y) - 1)
    return Y[idx]


def _next(Y: np.ndarray, at: int, period: int, back: bool = False) -> int | None:
    """Where the repetition after the one starting at ``at`` (lasting about ``period`` rows) starts (``back``:
    where the one before it starts): within :data:`DRIFT` of a period on (or back), the first row where the
    way the body goes comes back to the way it went at ``at`` (its :func:`_trace` within :data:`ALIKE` of twice
    the spread of the repetition, at a local minimum), else the nearest; None past the take's ends."""
    near, far = max(1, int(period / DRIFT)), int(np.ceil(period * DRIFT))
    lo, hi = (at - far, at - near) if back else (at + near, at + far)
    lo, hi = max(0, lo), min(len(Y) - 1, hi)
    if lo > hi:
        return None
    ref = _trace(Y, at, period)
    cost = np.array([float(((_trace(Y, u, period) - ref) ** 2).sum(axis=1).mean()) for u in range(lo, hi + 1)])
    P = Y[at : at + period] if not back else Y[max(0, at - period) : at]
    spread = float(((P - P.mean(axis=0)) ** 2).sum(axis=1).mean()) if len(P) else 0.0
    order = np.arange(len(cost)) if not back else np.arange(len(cost))[::-1]
    minima = [i for i in order.tolist()
              if (i == 0 or cost[i] <= cost[i - 1]) and (i == len(cost) - 1 or cost[i] <= cost[i + 1])]  # fmt: skip
    good = [i for i in minima if cost[i] <= 2 * ALIKE * spread]
    return lo + (good[0] if good else int(np.argmin(cost)))


def _alike(Y: np.ndarray, a: int, b: int, c: int, points: int = POINTS) -> float:
    """How unlike the path ``[a, b)`` is to ``[b, c)``: each resampled to ``points`` moments and aligned by
    dynamic time warping (a repetition that lingers, or strokes once where the last stroked three times, follows
    the same path), the mean squared distance along the alignment over twice the spread of both, as
    :func:`unlikeness` measures."""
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


def _grow(Y: np.ndarray, starts: list[int], free: np.ndarray) -> list[int]:
    """``starts`` (at least two: one repetition) grown forwards and backwards by repetitions that follow
    the path of their neighbour (:data:`ALIKE`) in rows no other bout holds."""
    while True:
        u = _next(Y, starts[-1], starts[-1] - starts[-2])
        if u is None or not free[starts[-1] : u].all() or _alike(Y, starts[-2], starts[-1], u) > ALIKE:
            break
        starts.append(u)
    while True:
        u = _next(Y, starts[0], starts[1] - starts[0], back=True)
        if u is None or not free[u : starts[0]].all() or _alike(Y, u, starts[0], starts[1]) > ALIKE:
            break
        starts.insert(0, u)
    return starts


def _onset(U: np.ndarray, lags: np.ndarray, starts: list[int]) -> int:
    """Where the bout's motion begins: the earliest row, less than a repetition before its first full one,
    from which every row on repeats at about the first repetition's period (:func:`unlikeness` within
    :data:`ALIKE`, the lag within :data:`DRIFT`'s square root of it), so the repetitions start where the body
    leaves what it did before."""
    a, b = starts[0], starts[1]
    near = (lags >= (b - a) / np.sqrt(DRIFT)) & (lags <= (b - a) * np.sqrt(DRIFT))
    at = a
    while at - 1 > a - (b - a) and at - 1 >= 0 and float(U[near, at - 1].min(initial=np.inf)) <= ALIKE:
        at -= 1
    return at


def _chains(Y: np.ndarray, lags: np.ndarray) -> list[list[int]]:
    """The bouts of ``Y`` (rows at :data:`RATE_HZ`), each the rows where its repetitions start and, last, where
    the last one ends.  The row that repeats best is taken first: its period the lag it repeats best at
    (:func:`_period`), grown both ways (:func:`_grow`), then started again from where its motion begins
    (:func:`_onset`) so every repetition starts at that point of its cycle."""
    n = len(Y)
    if lags.size == 0:
        return []
    U = unlikeness(Y, lags)
    best = U.min(axis=0)
    free = np.ones(n, dtype=bool)
    tried = best > ALIKE
    out: list[list[int]] = []
    while not tried.all():
        t = int(np.argmin(np.where(tried, np.inf, best)))
        tried[t] = True
        period = int(lags[_period(U[:, t])])
        if t + 2 * period > n or not free[t : t + 2 * period].all():
            continue
        starts = _grow(Y, [t, t + period], free)
        onset = _onset(U, lags, starts)
        if DEBUG:
            print('seed', t, period, starts, 'onset', onset)
        if onset < starts[0]:
            phased = [onset]
            while phased[-1] < starts[-1] - (starts[-1] - starts[-2]) / 2:
                u = _next(Y, phased[-1], starts[1] - starts[0] if len(phased) == 1 else phased[-1] - phased[-2])
                if u is None or not free[phased[-1] : u].all():
                    break
                phased.append(u)
            if len(phased) >= len(starts) - 1:
                starts = phased
        if len(starts) - 1 < MIN_REPEATS:
            continue
        free[starts[0] : starts[-1]] = False
        tried[starts[0] : starts[-1]] = True
        out.append(starts)
    return sorted(out)


def bouts(Z: np.ndarray, fps: float, spans: list[tuple[int, int]] | None = None) -> list[Bout]:
    """The bouts of repetitions of a take (``Z``: its filtered, reduced rows at ``fps``), in take order, each
    found inside one of ``spans`` (rows [a, b): the take's activities; default the whole take)."""
    g = step(fps)
    found: list[Bout] = []
    for a, b in spans or [(0, len(Z))]:
        Y = np.asarray(Z[a:b:g], dtype=float)
        n = len(Y)
        lags = np.arange(max(2, round(MIN_PERIOD_S * fps / g)), min(round(MAX_PERIOD_S * fps / g), n // 2) + 1)
        for starts in _chains(Y, lags):
            rows = [min(a + s * g, b - 1) for s in starts]
            found.append(Bout(np.array(rows[:-1]), rows[-1]))
    return found


#: a repetition's start moves onto the nearest primitive boundary within this share of its period
SNAP = 0.25


PHASE = "none"
SEEDS = "primitives"


def _phased(rows: np.ndarray, strengths: np.ndarray, marks: list[int]) -> list[int]:
    """``marks`` (a bout's starts and its end, rows) moved by one share of each repetition, the share at which
    the primitive boundaries met (each the nearest within :data:`SNAP` of a period) are strongest in sum:
    every repetition starts at the point of its cycle where the body most plainly leaves one movement for the
    next (a rest, a deep slowing), and where the bout's first repetition starts."""
    periods = np.diff(marks).astype(float)
    a, b = marks[0], marks[1]
    candidates = [0.0] + [(r - a) / (b - a) for r in rows.tolist() if a < r < b]

    def met(share: float) -> tuple[float, list[int]]:
        at = [m + share * periods[min(k, len(periods) - 1)] for k, m in enumerate(marks)]
        total, placed = 0.0, []
        for k, r in enumerate(at):
            within = SNAP * periods[min(k, len(periods) - 1)]
            j = int(np.argmin(np.abs(rows - r)))
            if abs(rows[j] - r) <= within:
                total += float(strengths[j])
                placed.append(int(rows[j]))
            else:
                placed.append(round(r))
        return total, placed

    return max((met(share) for share in candidates), key=lambda x: x[0])[1]


def _ends(Y: np.ndarray, rows: np.ndarray, rep: list[int]) -> list[int]:
    """``rep`` (starts and end, rows) with one more repetition at either end when it follows its neighbour's
    path (:func:`_alike` within :data:`ALIKE`), each starting or ending on the primitive boundary nearest a
    period on: moved to another point of its cycle, a bout may have left a whole repetition out."""
    first = rep[0] - (rep[1] - rep[0])
    c = _snap(rows, first, SNAP * (rep[1] - rep[0]))
    if c >= 0 and _alike(Y, c, rep[0], rep[1]) <= ALIKE:
        rep = [c, *rep]
    last = rep[-1] + (rep[-1] - rep[-2])
    c = _snap(rows, last, SNAP * (rep[-1] - rep[-2]))
    if c < len(Y) and _alike(Y, rep[-2], rep[-1], c) <= ALIKE:
        rep = [*rep, c]
    return rep


def cuts(seg, R: np.ndarray | None = None) -> tuple[np.ndarray, list[tuple[int, int, int]]]:
    """The repetition level of a segmented take (a :class:`core.Segmentation` at the primitive level) from
    its recurrence, read in ``R`` (default its detail): the cuts (rows), and every bout as (first row, last
    row, repetitions); each start moved onto the nearest primitive boundary within :data:`SNAP` of its period,
    and outside bouts the rests (primitive boundaries of 90 degrees or more) kept."""
    rows = np.array([0, *seg.boundaries.tolist(), seg.frames - 1], dtype=np.int64)
    power = np.array([0.0, *seg.strengths.tolist(), 0.0])
    Y = seg.detail if R is None else R
    if SEEDS == "primitives":
        found = [Bout(np.array(b[:-1]), b[-1]) for b in bouts_from(Y, seg.fps, rows[:-1])]
    else:
        found = bouts(Y, seg.fps)
    marks: set[int] = set()
    inside = np.zeros(seg.frames, dtype=bool)
    spans = []
    for bout in found:
        rep = [*bout.starts.tolist(), bout.end]
        if PHASE == "primitives":
            rep = [min(r, seg.frames - 1) for r in _phased(rows, power, rep)]
            rep = _ends(Y, rows, rep)
        periods = np.diff(rep)
        placed = sorted({_snap(rows, r, SNAP * float(periods[min(k, len(periods) - 1)])) for k, r in enumerate(rep)})
        if len(placed) - 1 < MIN_REPEATS:
            continue
        marks |= set(placed)
        inside[placed[0] + 1 : placed[-1]] = True
        spans.append((placed[0], placed[-1], len(placed) - 1))
    pairs = zip(seg.boundaries.tolist(), seg.strengths.tolist(), strict=True)
    rests = [int(r) for r, s in pairs if s >= 90 and not inside[r]]
    out = np.array(sorted((marks | set(rests)) - {0, seg.frames - 1}), dtype=np.int64)
    return out, spans


def _snap(rows: np.ndarray, r: int, within: float) -> int:
    """``r`` moved onto the nearest of ``rows`` when one lies within ``within`` rows."""
    j = int(np.argmin(np.abs(rows - r)))
    return int(rows[j]) if abs(int(rows[j]) - r) <= within else int(r)


#: a way comes back where its trace lies within this share of how far it went from it since
RETURN = 0.3


def _returns(Y: np.ndarray, at: int, h: int, longest: int) -> int | None:
    """The first row after ``at`` where the way the body goes comes back to the way it went at ``at`` (rows
    ``at - h .. at + h`` against as many about that row): the first local minimum of that distance that lies
    within :data:`RETURN` of the farthest the way went before it; None when it never does within ``longest``
    rows."""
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
    """The repetitions that start at ``at`` and go on, each next one where the way comes back
    (:func:`_returns`), while each follows the path of the one before (:func:`_alike`) in rows no other
    bout holds: the starts, and last where the last one ends."""
    starts = [at]
    while True:
        u = _returns(Y, starts[-1], h, longest)
        if u is None or not free[starts[-1] : u].all():
            break
        if len(starts) >= 2 and _alike(Y, starts[-2], starts[-1], u) > ALIKE:
            break
        starts.append(u)
    if len(starts) >= 3:  # the first repetition is checked against the second
        return starts
    return []


def bouts_from(Y: np.ndarray, fps: float, seeds: np.ndarray) -> list[list[int]]:
    """Bouts read from where the way comes back, each from one of ``seeds`` (rows of ``Y`` at ``fps``): the
    chain that covers most rows first, then the most of the rest, and so on."""
    g = step(fps)
    S = np.asarray(Y, dtype=float)[::g]
    n = len(S)
    longest = round(MAX_PERIOD_S * fps / g)
    h = max(1, round(0.05 * fps / g))
    free = np.ones(n, dtype=bool)
    out = []
    at = sorted({min(round(r / g), n - 1) for r in np.asarray(seeds).tolist()})
    chains = {r: chain(S, r, h, longest, free) for r in at}  # each seed's chain, made again only when a bout
    while True:                                               # taken since cuts into it
        best = max(chains.values(), key=lambda c: (c[-1] - c[0]) if c else -1, default=[])
        if not best:
            return sorted(out)
        free[best[0] : best[-1]] = False
        out.append([min(r * g, len(Y) - 1) for r in best])
        for r, c in list(chains.items()):
            if not free[r]:
                del chains[r]
            elif c and not free[c[0] : c[-1]].all():
                chains[r] = chain(S, r, h, longest, free)
