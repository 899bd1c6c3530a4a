"""Repetitions: where a repeated pattern of kinds, or an activity's own period, starts each time; which are loops.

A bout is a run of primitives whose kinds repeat one pattern (a stroke down
and back, a gait cycle's primitives) at least :data:`MIN_REPEATS` times in a
row.  Bouts are taken greedily, the one covering most primitives first (the
shorter pattern on ties), so a bout of strokes is not read as half as many
double strokes.

A pattern is read at a multiple of its length when the primitives that
multiple apart are far more alike than those one pattern apart (a cycle whose
two halves look alike, :data:`HALVING`), and a bout grows at its ends by
repetitions that start with the pattern's first kind and last about as long
as its typical one (:data:`DURATION`), whatever primitives they hold; the
last one ends at the pause after the bout when that is longer than any
inside it.

A bout that begins where another ends, with no pause between, their
repetitions about as long and the repetitions at the seam of one path, is
the same work (:func:`joined`): a posture drifting under it moves a kind's
paths apart until they part in two.

Repetitions whose primitives vary (a reach, one to three strokes, the
return) make a bout too (:func:`_anchored`): one kind recurs in a row, each
repetition lasting about as long as the typical one before it and sharing
kinds with the one before.  Such a run is taken before an exact repeat when it covers more
(:data:`ANCHORED_OVER`), and gives way to one spanning it with more repetitions.

The phase (:data:`PHASE`): every repetition of a bout starts at the same
point of its cycle, where the bout's first full repetition starts; the other
rule, the rotation of the pattern whose starts are slowest on average, scored
lower on every measure (bench/repetitions.py, ``phase_table``).  A bout that begins less than a
repetition after a hold starts where the body leaves the hold (:func:`_from_hold`): a cycle that leaves
its start at speed and first slows a part of the way through is first seen as a pattern of kinds from
that slowing, so the repetitions found from it would each start that far into the cycle.  Outside
bouts only the rests stay (primitive boundaries of strength 90 degrees or
more), so the repetition level cuts a take into repetitions and the
movements between them.

An activity (:mod:`core.activities`) that the bouts of kinds cover less
than :data:`UNCOVERED` of is read for its own period (:mod:`core.periods`:
the stretch against itself at every lag, and against its left-right mirror
where the take has sides), and where it comes back its repetitions are cut
a period apart in the part no other bout reaches (:func:`_periodic`),
starting between primitive boundaries where none lies near.  A twist to the
left and the twist to the right after it are two such repetitions; their
primitives' kinds never repeat.

A repetition is a loop when its last pose comes back to its first within
:data:`LOOP_S` seconds of its own mean motion: played as a cycle, it jumps
where it wraps by no more than that long a stretch of its own motion, at
any frame rate.
"""

from __future__ import annotations

import bisect
import itertools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from . import hccplus, nesting, periods
from . import kinds as _kinds
from .baselines import speed

#: the fewest repetitions of a pattern that make a bout
MIN_REPEATS = 2
#: the longest pattern, in primitives
MAX_PERIOD = 8
#: a repetition is a loop when its first and last poses lie within this many seconds of its own mean motion
#: (its mean speed times this): two frames at 60 fps, the rate of the repeated-work generator it was chosen on
#: (bench/repetitions.py); counted in frames, a take had more loops at 60 fps than at 120 (CMU 12_01: 3 and 2)
LOOP_S = 2 / 60
#: which point of its cycle every repetition of a bout starts at: "slowest" (the rotation of the pattern whose
#: starts are slowest on average) or "start" (where the bout's first full repetition starts)
PHASE = "start"
#: a bout that begins less than a repetition after the body held still this long (seconds), and longer than it
#: rests anywhere inside the bout, starts its repetitions where the body leaves that hold (:func:`_from_hold`).
#: Chosen on the repeated-work generator's tuning seeds (bench/repetitions.py, ``hold_table``): at 0 or 0.1 s a
#: movement's own stop of 0.1 s inside a long cycle re-phased the bout after it (long cycles strict 0.843 ->
#: 0.824); 0.15-0.3 s give the same table there, and 0.3 s misses the shortest holds of the generator built
#: another way (bench/periodic.py: swaying 0.904 -> 0.856 strict at 1/3 s)
HOLD_S = 0.2
#: the fewest primitives a bout holds: two repetitions of one primitive are not yet a pattern
MIN_PRIMITIVES = 3
#: a bout's period is a multiple of the pattern's when the primitives that multiple apart are less than this
#: share as unlike as those one pattern apart
HALVING = 0.5
#: a repetition added at a bout's ends, where the kinds vary, lasts this share of its typical one
DURATION = (0.6, 1.6)
#: primitive boundaries at least this strong (degrees) are rests, kept between non-repeated movements
REST_STRENGTH = 90.0
#: a repetition whose primitives vary (a reach, a few strokes, the return) holds at most this many; this and
#: the three below were chosen by the worst repeated-work regime on the tuning seeds (bench/repetitions.py,
#: ``anchored_table``)
MAX_HELD = 16
#: ... and comes at least this many times in a row: fewer would be a coincidence of one kind recurring
MIN_VARYING = 3
#: ... each lasting within this factor of the typical one before it (the median of the run so far: one stroke or
#: three between a reach and its return). On the tuning seeds 2.0 leads the worst regime by 0.001 (fast, 0.914)
#: but its varying regime falls to 0.871 on seeds 106-117 (2.5: 0.916); 3.0 trails (0.911).  And sharing at least
#: this share of its kinds
STEADY = 2.5
SHARED_KINDS = 0.3
#: such a run is taken before an exact repeat of a pattern when it covers this many times as many primitives
#: (1: whenever it covers more; 1.5 trails on the worst regime of the tuning seeds, fast 0.908 against 0.911,
#: ``anchored_table``)
ANCHORED_OVER = 1.0


Bouts = list[list[tuple[int, int]]]


@dataclass(frozen=True)
class Level:
    """A take cut at the repetition level: boundaries (rows) and, per segment, its bout (-1: none), its
    number in the bout (1-based; 0: not a repetition), whether it is a loop, and the primitives it holds
    (``first``: index of its first primitive; it holds ``count``)."""

    boundaries: np.ndarray
    bouts: np.ndarray
    numbers: np.ndarray
    loops: np.ndarray
    first: np.ndarray
    count: np.ndarray


def _repeats(kinds: np.ndarray, period: int) -> np.ndarray:
    """For every start, how many times the ``period`` kinds from it repeat in a row (1: once)."""
    n = len(kinds)
    out = np.ones(n, dtype=np.int64)
    if n < 2 * period:
        return out
    same = kinds[:-period] == kinds[period:]
    at = np.arange(len(same))
    # run[i]: how many equal pairs in a row from i (the distance to the next unequal one)
    run = np.append(np.minimum.accumulate(np.where(same, len(same), at)[::-1])[::-1] - at, 0)
    out[: n - period + 1] = 1 + run[: n - period + 1] // period
    out[n - period + 1 :] = 0
    return out


def _period(P: np.ndarray, size: np.ndarray, first: int, period: int, count: int, max_period: int) -> int:
    """The period of a bout found at ``period`` (its primitives' paths ``P``, :func:`core.kinds.paths`, and
    their :func:`core.kinds.scales`): a multiple of it when the primitives one multiple apart are far more
    alike (:data:`HALVING`) than those one period apart, as in a cycle whose two halves are alike."""
    end = first + period * count

    def unlike(lag: int) -> float:
        return float(np.mean(_kinds.apart(P[first:end], lag, size[first:end])))

    lags = [period * m for m in range(2, max_period // period + 1) if period * count >= 2 * period * m]
    if not lags:
        return period
    best = min(lags, key=unlike)
    return best if unlike(best) < HALVING * unlike(period) else period


def _extend(kinds: np.ndarray, rows: np.ndarray, edges: np.ndarray, taken: np.ndarray,
            reps: list[tuple[int, int]], period: int) -> list[tuple[int, int]]:  # fmt: skip
    """``reps`` (primitive ranges [a, b)) grown on both sides by repetitions that start with the bout's first
    kind and last about as long as its typical one (:data:`DURATION`), whatever primitives they hold; one
    that can end at a pause longer than any inside the bout ends there, as the bout does."""
    n = len(kinds)
    anchor = kinds[reps[0][0]]
    typical = _typical(rows, reps)
    rests = edges >= REST_STRENGTH

    def fits(a: int, b: int) -> float:
        ratio = (rows[b] - rows[a]) / typical
        if taken[a:b].any() or not DURATION[0] <= ratio <= DURATION[1]:
            return np.inf
        return abs(np.log(ratio))

    while True:  # forwards: the next repetition ends where the anchor comes again, at a rest, or at the end
        a = reps[-1][1]
        if a >= n or kinds[a] != anchor:
            break
        ends = [b for b in range(a + 1, min(n, a + 2 * period) + 1) if b == n or kinds[b] == anchor or rests[b]]
        inner = max(float(edges[reps[0][0] + 1 : a + 1].max(initial=0.0)), REST_STRENGTH)
        # the first pause ends the bout when the repetition fits there: a later one would hold it inside
        pause = next((b for b in ends if edges[b] > inner), None)
        cost, b = (fits(a, pause), pause) if pause is not None else (np.inf, 0)
        if not np.isfinite(cost):
            cost, b = min(((fits(a, b), b) for b in ends), default=(np.inf, 0))
        if not np.isfinite(cost):
            break
        reps.append((a, b))
    while True:  # backwards: the previous one starts with the anchor
        b = reps[0][0]
        starts = [a for a in range(max(0, b - 2 * period), b) if kinds[a] == anchor]
        cost, a = min(((fits(a, b), a) for a in starts), default=(np.inf, 0))
        if not np.isfinite(cost):
            break
        reps.insert(0, (a, b))
    return reps


def _typical(rows: np.ndarray, reps: list[tuple[int, int]]) -> float:
    """The median length (rows) of the repetitions ``reps`` (primitive ranges [a, b))."""
    return _median(sorted(int(rows[b] - rows[a]) for a, b in reps))


def _anchored(work: np.ndarray, rows: np.ndarray) -> tuple[float, list[tuple[int, int]]]:
    """The best run of repetitions that start with one kind and hold varying primitives between (a reach,
    one to three strokes, the return): the kind recurs :data:`MIN_VARYING` or more times in a row, each
    repetition 2 to :data:`MAX_HELD` primitives, lasting within :data:`STEADY` of the run's typical one and sharing
    :data:`SHARED_KINDS` of its kinds.  Returns what the run is worth (:func:`_worth`, in primitives) and
    its repetitions (primitive ranges [a, b)).

    The run worth most gives way to one that spans it with more repetitions (:func:`_finer`)."""
    runs: list[tuple[float, list[tuple[int, int]]]] = []
    free = np.flatnonzero(work >= 0)
    taken = np.concatenate([[0], np.cumsum(work < 0)])  # taken[j]: primitives before j already in a bout
    order = free[np.argsort(work[free], kind="stable")]  # every free primitive, by kind, in take order
    starts = np.flatnonzero(np.diff(work[order], prepend=-1, append=-1))
    for lo, hi in itertools.pairwise(starts.tolist()):
        if hi - lo <= MIN_VARYING:  # too few occurrences to come back MIN_VARYING times
            continue
        at = order[lo:hi]
        run: list[tuple[int, int]] = []
        lengths: list[int] = []  # the run's repetitions' lengths (rows), kept sorted for their median
        shares: list[float] = []
        for a, b in zip(at[:-1].tolist(), at[1:].tolist(), strict=True):
            ok = 2 <= b - a <= MAX_HELD and taken[b] == taken[a]
            share = _shared(work, rows, run[-1], (a, b), _median(lengths)) if ok and run else 0.0
            if not ok or (run and share < SHARED_KINDS):
                _keep(runs, run, shares)
                run, lengths, shares = [], [], []
            if ok:
                shares.append(share)
                run.append((a, b))
                bisect.insort(lengths, int(rows[b] - rows[a]))
        _keep(runs, run, shares)
    if not runs:
        return 0.0, []
    return _finer(runs, _most(runs))


def _median(ordered: list[int]) -> float:
    """The median of a sorted, non-empty list (as :func:`numpy.median` gives it), without sorting it again."""
    n = len(ordered)
    return (ordered[(n - 1) // 2] + ordered[n // 2]) / 2


def _shared(work: np.ndarray, rows: np.ndarray, before: tuple[int, int], after: tuple[int, int],
            typical: float) -> float:  # fmt: skip
    """The share of kinds repetition ``after`` has in common with ``before`` (Jaccard), or 0 when it does not
    start where that one ends or lasts more than :data:`STEADY` times longer or shorter than ``typical`` (the
    median of the run so far): one short repetition (a single stroke) does not break a run whose repetitions
    hold one to three."""
    (pa, pb), (a, b) = before, after
    ratio = (rows[b] - rows[a]) / max(typical, 1)
    if pb != a or not 1 / STEADY <= ratio <= STEADY:
        return 0.0
    mine, theirs = set(work[a:b].tolist()), set(work[pa:pb].tolist())
    return len(mine & theirs) / len(mine | theirs)


def _keep(runs: list[tuple[float, list[tuple[int, int]]]], run: list[tuple[int, int]], shares: list[float]) -> None:
    """``run`` added to ``runs`` with its :func:`_worth`, when it has :data:`MIN_VARYING` repetitions."""
    if len(run) >= MIN_VARYING:
        runs.append((_worth(run, shares), list(run)))


def _worth(run: list[tuple[int, int]], shares: list[float]) -> float:
    """What a run is worth: its repetitions, each counted by its share of kinds in common with its neighbour,
    times the primitives a repetition typically holds (every rotation of a cycle is worth as much, and a kind
    that also recurs inside a repetition less)."""
    alike = shares[1] + sum(shares[1:])  # the first repetition counts as alike as the second
    return alike * _median(sorted(b - a for a, b in run))


def _finer(runs: list[tuple[float, list[tuple[int, int]]]],
           best: tuple[float, list[tuple[int, int]]]) -> tuple[float, list[tuple[int, int]]]:  # fmt: skip
    """``best``, or the run of ``runs`` that spans it with more repetitions (the most worth of those, again
    until none does): where a reach's strokes fall into primitives of changing kinds, one of those kinds
    can recur every few repetitions, and its run's long repetitions share more kinds (each holds most of
    them) than the reaches' run does, though the reaches' run spans the same work with every repetition."""
    while True:
        (a, b), count = (best[1][0][0], best[1][-1][1]), len(best[1])
        wider = [r for r in runs if r[1][0][0] <= a and r[1][-1][1] >= b and len(r[1]) > count]
        if not wider:
            return best
        best = _most(wider)


def _most(runs: list[tuple[float, list[tuple[int, int]]]]) -> tuple[float, list[tuple[int, int]]]:
    """The run of ``runs`` worth most; ties: the one that starts first."""
    return max(runs, key=lambda r: (r[0], -r[1][0][0]))


def bouts(kinds: np.ndarray, rows: np.ndarray, P: np.ndarray, edges: np.ndarray, slowness: np.ndarray, *,
          min_repeats: int = MIN_REPEATS, max_period: int = MAX_PERIOD) -> list[list[tuple[int, int]]]:  # fmt: skip
    """The bouts of a take's primitives, each a list of repetitions (primitive ranges [a, b)), in take order.

    ``kinds`` per primitive; ``rows``: each primitive's first row and, last, the take's last; ``P``: the
    primitives' paths (:func:`core.kinds.paths`); ``edges[j]``: the strength of the boundary before
    primitive j (the take's ends: infinite); ``slowness``: the body's speed where each primitive starts,
    for the phase."""
    kinds = np.asarray(kinds, dtype=np.int64)
    size = _kinds.scales(P)
    work = kinds.copy()  # a primitive taken into a bout gets a kind below 0 of its own: it matches nothing again
    n = len(work)
    found: list[list[tuple[int, int]]] = []

    def take(reps: list[tuple[int, int]], period: int) -> None:
        reps = _extend(kinds, rows, edges, work < 0, reps, period)
        for a, b in reps:
            work[a:b] = -1 - np.arange(a, b)
        found.append(reps)

    while True:
        best = None
        for p in range(1, min(max_period, n // min_repeats) + 1):
            reps = _repeats(work, p)
            cover = np.where((reps >= min_repeats) & (reps * p >= MIN_PRIMITIVES), reps * p, 0)
            i = int(np.argmax(cover))
            if cover[i] > 0 and (best is None or cover[i] > best[0]):
                best = (int(cover[i]), i, p, int(reps[i]))
        varying, held = _anchored(work, rows)
        if varying > ANCHORED_OVER * (best[0] if best else 0):
            take(held, max(b - a for a, b in held))
            continue
        if best is None:
            break
        _, i, p, r = best
        options = []
        for q in range(p if PHASE == "slowest" else 1):
            rq = int(_repeats(work, p)[i + q]) if i + q < n else 0
            if rq >= max(min_repeats, r - 1) and rq * p >= MIN_PRIMITIVES:
                options.append((float(np.mean(slowness[i + q + p * np.arange(rq)])), q, rq))
        _, q, r = min(options)
        first = i + q
        period = _period(P, size, first, p, r, max_period)
        r = r * p // period
        take([(first + k * period, first + (k + 1) * period) for k in range(r)], period)
    return sorted(found)


def joined(found: list[list[tuple[int, int]]], Z: np.ndarray, rows: np.ndarray,
           edges: np.ndarray) -> list[list[tuple[int, int]]]:  # fmt: skip
    """``found`` (bouts in take order) with each bout that begins where the one before it ends joined to it,
    when no pause lies between them, their repetitions last about as long (:data:`DURATION`) and the last
    repetition of the one and the first of the other have one path (within the kinds' tolerance): a body
    whose posture drifts under the work moves a kind's paths apart until they part in two, and the work
    goes on as one bout, numbered on."""
    out: list[list[tuple[int, int]]] = []
    for reps in found:
        if out:
            moved = _in_phase(out[-1], reps, edges)
            if _continues(out[-1], moved, Z, rows, edges):
                out[-1] = out[-1] + moved
                continue
        out.append(reps)
    return out


def _in_phase(before: list[tuple[int, int]], after: list[tuple[int, int]], edges: np.ndarray) -> list[tuple[int, int]]:
    """``after`` with every repetition starting where ``before``'s phase puts it, when it begins less than a
    repetition after ``before`` ends and no boundary between is stronger than any inside the two: where the
    kinds part, the pattern is first seen a primitive or two into the cycle.  Its last repetition keeps its
    end."""
    gap = after[0][0] - before[-1][1]
    if not 0 < gap < after[0][1] - after[0][0] or edges[before[-1][1] + 1 : after[0][0] + 1].max() > _seam(
        before, after, edges
    ):
        return after
    return [(a - gap, b - gap) for a, b in after[:-1]] + [(after[-1][0] - gap, after[-1][1])]


def _continues(before: list[tuple[int, int]], after: list[tuple[int, int]], Z: np.ndarray, rows: np.ndarray,
               edges: np.ndarray) -> bool:  # fmt: skip
    if before[-1][1] != after[0][0]:
        return False
    if edges[after[0][0]] > _seam(before, after, edges):
        return False
    if not DURATION[0] <= _typical(rows, after) / _typical(rows, before) <= DURATION[1]:
        return False
    last, first = before[-1], after[0]
    P = _kinds.paths(Z, [(rows[last[0]], rows[last[1]]), (rows[first[0]], rows[first[1]])])
    return float(_kinds.apart(P, 1)[0]) <= _kinds.TOLERANCE


def _seam(before: list[tuple[int, int]], after: list[tuple[int, int]], edges: np.ndarray) -> float:
    """The strongest a boundary between two bouts may be for them to be one work: as strong as any inside
    either (between its first primitive and its end), or a rest."""
    inner = (float(edges[reps[0][0] + 1 : reps[-1][1]].max(initial=0.0)) for reps in (before, after))
    return max(*inner, REST_STRENGTH)


def level(Z: np.ndarray, segments: Sequence[tuple[int, int]], kinds: np.ndarray, strengths: np.ndarray,
          paths: np.ndarray | None = None, fps: float = 60.0, loop_s: float | None = None,
          space: np.ndarray | None = None, stretches: Sequence[tuple[int, int]] = (),
          mirrored: np.ndarray | None = None, finer: bool = False) -> Level:  # fmt: skip
    """The repetition level of a take from its primitives (``segments``, rows), their ``kinds`` and the
    strengths of the boundaries between them (``paths``: the primitives' :func:`core.kinds.paths` in
    ``space``, the rows kinds are read in, default ``Z``, when the caller has them).

    ``stretches``: the take's activities (rows); one that the bouts of kinds leave mostly uncovered is a bout
    when it comes back to itself (:func:`core.periods.period`, its ``mirrored`` rows too), its repetitions cut
    a period apart (:func:`_periodic`).  Bouts whose blocks repeat (the strokes of one slice, then the
    next's) are read a block at a time (:func:`core.nesting.coarser`), or a repetition at a time when
    ``finer``."""
    s = speed(Z)
    m = len(segments)
    rows = np.array([a for a, _ in segments] + ([segments[-1][1]] if m else []), dtype=np.int64)
    edges = np.full(m + 1, np.inf)
    edges[1:m] = strengths
    rests = edges >= REST_STRENGTH
    space = Z if space is None else space
    P = _kinds.paths(space, segments) if paths is None else paths
    found = bouts(np.asarray(kinds), rows, P, edges, s[rows[:m]]) if m else []
    found = joined(found, space, rows, edges) if m else []
    if finer and m:
        found = _inner(found, np.asarray(kinds), rows, P, edges, s[rows[:m]])
    if m and len(stretches):
        spans = _periodic(found, space, mirrored, rows, edges, stretches, fps)
    else:
        spans = [[(int(rows[a]), int(rows[b])) for a, b in reps] for reps in found]
    # the body leaves a rest where the movement after it starts, and never before the rest's last still row
    stills = [(a, b, max(c, b + 1)) for a, b, _, c in hccplus.rests(s, fps)[1]]
    spans = _from_hold(spans, space, fps, stills)
    if not finer and len(spans) > 0:
        spans = nesting.coarser(spans, space, s, _resting(s), rows, DURATION, STEADY, MIN_REPEATS)
    return _cut(Z, rows, rests, spans, fps, loop_s)


def _from_hold(spans: Bouts, Y: np.ndarray, fps: float, stills: list[tuple[int, int, int]]) -> Bouts:
    """``spans`` (bouts of row ranges) with each bout that begins less than a repetition after a hold
    re-phased to start where the body leaves it, every later start moved back by the same share of the
    repetition before it: the pattern of kinds was first seen a primitive into the cycle.

    ``stills``: HCC+'s rests in take order, each (first row, last row, where the body leaves it).  A hold
    lasts :data:`HOLD_S` or more, longer than any rest inside the bout, with no bout between it and this one.
    The bout is re-phased only when the stretch from the hold is like the part of the next repetition it
    stands for, and the first repetition so cut like the second (within the kinds' tolerance)."""
    out: Bouts = []
    prev = 0
    lo, hi, leave = (np.array([x[i] for x in stills], dtype=np.int64) for i in range(3))
    long = hi - lo + 1 >= HOLD_S * fps
    for reps in spans:
        first, end = reps[0][0], reps[-1][1]
        at, to = np.searchsorted(lo, [first, end])  # the rests starting inside the bout, and those before it
        inner = int((hi - lo)[at:to][hi[at:to] <= end].max(initial=-1))
        holds = np.flatnonzero(long[:at] & (hi[:at] >= prev) & (hi[:at] - lo[:at] > inner))
        prev = end
        hold = int(leave[holds[-1]]) if holds.size else first
        share = (first - hold) / (reps[0][1] - first)
        if not 0 < share < 1 or len(reps) < 2:
            out.append(reps)
            continue
        starts = [a for a, _ in reps]
        moved = [hold] + [b - round(share * (b - a)) for a, b in itertools.pairwise(starts)]
        ends = [*moved[1:], end]
        lead = _kinds.paths(Y, [(moved[0], first), (moved[1], starts[1])])
        whole = _kinds.paths(Y, [(moved[0], ends[0]), (moved[1], ends[1])])
        if max(float(_kinds.apart(lead, 1)[0]), float(_kinds.apart(whole, 1)[0])) > _kinds.TOLERANCE:
            out.append(reps)
            continue
        out.append(list(zip(moved, ends, strict=True)))
    return out


def _resting(s: np.ndarray) -> float:
    """The speed (per row) below which a stretch holds still: HCC+'s rests, :data:`core.hccplus.REST` of the
    take's moving speed."""
    return hccplus.REST * float(np.percentile(s, hccplus.MOVING_PERCENTILE)) if len(s) else 0.0


def _inner(found: list[list[tuple[int, int]]], kinds: np.ndarray, rows: np.ndarray, P: np.ndarray, edges: np.ndarray,
           slowness: np.ndarray) -> list[list[tuple[int, int]]]:  # fmt: skip
    """``found`` with every repetition that holds a bout of its own (:func:`bouts` over its primitives alone:
    the strokes of one slice, the steps of a stride) cut into that bout's repetitions, the rest of it left
    outside any bout: the finer scale of nested repetitions."""
    out: list[list[tuple[int, int]]] = []
    for reps in found:
        kept: list[tuple[int, int]] = []
        for a, b in reps:
            ends = edges[a : b + 1].copy()
            ends[[0, -1]] = np.inf
            inside = bouts(kinds[a:b], rows[a : b + 1], P[a:b], ends, slowness[a:b]) if b - a >= MIN_PRIMITIVES else []
            if not inside:
                kept.append((a, b))
                continue
            if kept:
                out.append(kept)
                kept = []
            out += [[(a + i, a + j) for i, j in inner] for inner in inside]
        if kept:
            out.append(kept)
    return out


def _cut(Z: np.ndarray, rows: np.ndarray, rests: np.ndarray, found: list[list[tuple[int, int]]], fps: float,
         loop_s: float | None) -> Level:  # fmt: skip
    """The level's segments from the bouts ``found`` (repetitions as row ranges [a, b)): every repetition,
    and outside the bouts the movements between the rests (primitive boundaries ``rows`` where ``rests``)."""
    m = len(rows) - 1
    if m <= 0:
        return Level(np.empty(0, dtype=np.int64), np.full(1, -1), np.zeros(1, dtype=np.int64), np.zeros(1, dtype=bool),
                     np.zeros(1, dtype=np.int64), np.ones(1, dtype=np.int64))  # fmt: skip
    inside = np.zeros(int(rows[-1]) + 1, dtype=np.int64)  # per row: 1 + the bout it lies in, 0: none
    starts: dict[int, tuple[int, int]] = {}  # a repetition's first row -> its bout and number
    heads = {int(rows[0])}
    for bout, reps in enumerate(found):
        for k, (lo, hi) in enumerate(reps):
            inside[lo:hi] = bout + 1
            starts[lo] = (bout, k + 1)
            heads |= {lo, hi}
    free = [not inside[rows[j] : rows[j + 1]].any() for j in range(m)]
    heads |= {int(rows[j]) for j in range(1, m) if rests[j] and free[j] and free[j - 1]}
    at = np.array(sorted(h for h in heads if h < rows[-1]), dtype=np.int64)
    ends = np.append(at[1:], rows[-1])
    bout = np.array([starts.get(int(a), (-1, 0))[0] for a in at], dtype=np.int64)
    numbers = np.array([starts.get(int(a), (-1, 0))[1] for a in at], dtype=np.int64)
    # the primitives each segment overlaps: the one it starts in and every one starting before it ends
    first = np.searchsorted(rows[:m], at, side="right") - 1
    count = np.searchsorted(rows[:m], ends, side="left") - first
    loops = np.array([bool(n) and is_loop(Z[a : b + 1], fps, loop_s) for a, b, n in
                      zip(at.tolist(), ends.tolist(), numbers.tolist(), strict=True)], dtype=bool)  # fmt: skip
    return Level(at[1:], bout, numbers, loops, first, count)


#: an activity is read for its period when the bouts of kinds cover less than this share of it.  Reading every
#: activity for its period, whatever the kinds cover, raised the exercises' frames in bouts (0.921 -> 0.935) and
#: lowered nearly every generator row (strokes 0.997 -> 0.990, loops 0.953 -> 0.913, the other generator's fast
#: variant 0.954 -> 0.830 phase-free); 0.3 and 0.7 gave the exercises 0.784 and 0.850 (0.847 at 0.5, before a
#: bout spanned its activity; bench/periods.py)
UNCOVERED = 0.5


def _periodic(found: Bouts, Y: np.ndarray, mirrored: np.ndarray | None, rows: np.ndarray, edges: np.ndarray,
              stretches: Sequence[tuple[int, int]], fps: float) -> Bouts:  # fmt: skip
    """``found`` (bouts of primitive ranges) as bouts of row ranges, with a bout in each of ``stretches``
    (rows) that they cover less than :data:`UNCOVERED` of and that comes back to itself: its repetitions start
    a period apart (:func:`core.periods.starts`), in the longest part of it no other bout reaches; the bouts
    of kinds lying wholly inside it give way.  A stretch moving slower on average than HCC+'s rests
    (:data:`core.hccplus.REST` of the take's moving speed) holds still: its noise is no period."""
    out = [[(int(rows[a]), int(rows[b])) for a, b in reps] for reps in found]
    s = speed(Y)
    resting = _resting(s)
    for a, b in stretches:
        inside = np.zeros(b - a, dtype=bool)
        for reps in out:
            inside[max(reps[0][0] - a, 0) : max(min(reps[-1][1], b) - a, 0)] = True
        if inside.mean() >= UNCOVERED:
            continue
        kept = [reps for reps in out if not (reps[0][0] >= a and reps[-1][1] <= b)]
        lo, hi = _free(kept, a, b)
        if hi - lo <= 2 or float(s[lo:hi].mean()) < resting:
            continue
        period = periods.period(Y[lo:hi], fps, None if mirrored is None else mirrored[lo:hi])
        if period is None:
            continue
        at = np.flatnonzero((rows >= lo) & (rows <= hi))
        flip = None if mirrored is None else mirrored[lo : hi + 1]
        heads = periods.starts(Y[lo : hi + 1], flip, period, rows[at] - lo, edges[at], fps)
        if len(heads) < MIN_REPEATS + 1:
            continue
        out = sorted([*kept, [(lo + i, lo + j) for i, j in itertools.pairwise(heads)]])
    return out


def _free(bouts_: list[list[tuple[int, int]]], a: int, b: int) -> tuple[int, int]:
    """The longest part of rows [a, b) that none of ``bouts_`` (row ranges) reaches."""
    taken = sorted((r[0][0], r[-1][1]) for r in bouts_)
    best, at = (a, a), a
    for lo, hi in [*taken, (b, b)]:
        if min(lo, b) - at > best[1] - best[0]:
            best = (at, min(lo, b))
        at = max(at, hi)
        if at >= b:
            break
    return best


def is_loop(Y: np.ndarray, fps: float = 60.0, loop_s: float | None = None) -> bool:
    """Whether the path ``Y`` (its rows at ``fps``, first to last) comes back to its first pose within
    ``loop_s`` seconds (default :data:`LOOP_S`) of its own mean motion."""
    if len(Y) < 3:
        return False
    step = float(np.linalg.norm(np.diff(Y, axis=0), axis=1).mean())
    seconds = LOOP_S if loop_s is None else loop_s
    return step > 0 and float(np.linalg.norm(Y[-1] - Y[0])) <= seconds * fps * step
