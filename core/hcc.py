"""Hierarchical cosine clustering, HCC (step 5 of the paper).

Every velocity starts as its own cluster.  The adjacent pair with the
smallest cosine distance (lowest position on ties) is merged while that
distance is <= 1; when every adjacent distance exceeds 1 (an angle above
90 degrees) the clusters are the motion primitives.

A cluster is a run of velocities ``s..e``; it covers rows ``s..e+1`` and its
vector is the least-squares slope of those rows against the row index.

Speed comes in two phases.  On takes of ``hcc_batches.MIN_ROWS`` rows or
more, :mod:`.hcc_batches` first does the merges in exact vectorised batches
(runs of merges that only use distances known when the run starts), while
such runs are long, with the take split at walls (:mod:`.hcc_walls`: rows
HCC never merges across, checked after the run) so that each part runs on
its own.  A heap of adjacent-pair distances with lazy invalidation then
finishes from the partition reached: O(n log n) merges.
Each cluster keeps two sums over the rows it *owns*
(``s..e``; row ``e+1`` belongs to the next cluster): of ``z``, and of
``(t - s) z`` with time counted from the cluster's own first row, so a merge
and a slope each cost O(k).  The local origin keeps those sums near the
data's magnitude, where global prefix sums of ``t * z`` would lose digits to
cancellation on long takes.  :mod:`.hcc_naive` is the literal transcription
used as the test oracle; both phases, alone or together, return identical
boundaries to it.
"""

from __future__ import annotations

import heapq
import math
import operator

import numpy as np

from . import hcc_batches, hcc_walls
from .checks import as_trajectory
from .cosine import ZERO_NORM, adjacent


def _limits(threshold: float | np.ndarray, n: int) -> np.ndarray:
    if np.ndim(threshold) == 0:
        return np.full(n, float(threshold))
    limits = np.asarray(threshold, dtype=np.float64)
    if limits.shape != (n,):
        raise ValueError(f"threshold must be a number or one value per row ({n}), got shape {limits.shape}")
    return limits


def _start_partition(Z: np.ndarray, start: np.ndarray | None) -> np.ndarray:
    m = len(Z) - 1
    if start is None:
        return np.arange(m)
    starts = np.unique(np.asarray(start, dtype=np.int64))
    if starts[0] != 0 or starts[-1] >= m:
        raise ValueError(f"start rows must begin at 0 and lie below {m}, got {starts[0]}..{starts[-1]}")
    return starts


def clusters(
    Z: np.ndarray, threshold: float | np.ndarray = 1.0, start: np.ndarray | None = None
) -> list[tuple[int, int]]:
    """Final clusters as ``(first_row, last_row)`` pairs covering every row of ``Z``.

    ``threshold`` is the cosine distance up to which adjacent clusters merge:
    1.0, a right angle, in the paper.  It may also be one value per row,
    applying to the pair of clusters that meet at that row.  ``start``
    (first rows of clusters, from 0) begins from coarser clusters than single
    velocities.  Both are for HCC+; the paper's HCC uses neither.
    """
    Z = as_trajectory(Z, name="Z")
    limit = _limits(threshold, len(Z))
    starts = _start_partition(Z, start)
    if len(Z) < hcc_batches.MIN_ROWS:
        return _one_at_a_time(Z, limit.tolist(), starts)
    return _walled(Z, limit, starts)


def _walled(
    Z: np.ndarray,
    limit: np.ndarray,
    starts: np.ndarray,
    min_batch: float = hcc_batches.MIN_BATCH,
    min_part: float = hcc_walls.MIN_PART,
) -> list[tuple[int, int]]:
    """Both phases with merging forbidden at tentative walls, which are checked afterwards.

    Where a wall fails its check, the stretch between the nearest walls that
    held is run again on its own and those walls are checked again; should
    one of them fail too, the whole take is run without walls (:mod:`.hcc_walls`).
    """
    walls = hcc_walls.tentative(Z, limit, starts, min_part)
    spans, left, right = _run(Z, limit, starts, walls, min_batch)
    bad = hcc_walls.failed(Z, limit, walls, left, right) if walls.size else walls
    if not bad.size:
        return spans
    m = len(Z) - 1
    edges = np.r_[0, np.setdiff1d(walls, bad), m]
    redo = np.unique(np.searchsorted(edges, bad) - 1)  # stretches edges[r]..edges[r + 1] holding a failed wall
    kept = [(a, b) for a, b in spans if not any(edges[r] <= a and b <= edges[r + 1] for r in redo.tolist())]
    recheck = []
    for lo, hi in zip(edges[redo].tolist(), edges[redo + 1].tolist()):
        again, inner_left, inner_right = _stretch(Z, limit, starts, lo, hi, min_batch)
        kept += again
        # the side of each bounding wall that was run again is known only from this run
        left = np.concatenate([left[:, left[0] != hi], inner_left], axis=1)
        right = np.concatenate([right[:, right[0] != lo], inner_right], axis=1)
        recheck += [w for w in (lo, hi) if 0 < w < m]
    if hcc_walls.failed(Z, limit, np.unique(recheck), left, right).size:
        return _run(Z, limit, starts, walls[:0], min_batch)[0]
    return sorted(kept)


def _run(
    Z: np.ndarray, limit: np.ndarray, starts: np.ndarray, walls: np.ndarray, min_batch: float
) -> tuple[list[tuple[int, int]], np.ndarray, np.ndarray]:
    """HCC with merging forbidden at ``walls``: its clusters and the clusters recorded beside each wall."""
    run = limit.copy()
    run[walls] = -np.inf
    watch = hcc_walls.Watch(len(Z) - 1, starts, walls) if walls.size else None
    spans = _one_at_a_time(Z, run.tolist(), hcc_batches.merge(Z, run, starts, min_batch, watch), watch)
    if watch is None:
        return spans, np.empty((2, 0), np.int64), np.empty((2, 0), np.int64)
    return spans, *watch.records()


def _stretch(
    Z: np.ndarray, limit: np.ndarray, starts: np.ndarray, lo: int, hi: int, min_batch: float
) -> tuple[list[tuple[int, int]], np.ndarray, np.ndarray]:
    """HCC between the walls ``lo`` and ``hi`` alone: its clusters, and the clusters recorded inside each wall.

    One velocity beyond each wall (when there is one) makes the wall an inner
    row, so the run records the clusters that grow against it.
    """
    m = len(Z) - 1
    a, b = lo - (lo > 0), hi + (hi < m)
    walls = np.array([w - a for w in (lo, hi) if 0 < w < m], np.int64)
    inside = starts[(starts >= lo) & (starts < hi)] - a
    sub = np.unique(np.r_[0, inside, walls])  # the velocities beyond the walls stand alone
    spans, left, right = _run(Z[a : b + 1], limit[a : b + 1], sub, walls, min_batch)
    spans = [(s + a, e + a) for s, e in spans if lo <= s + a and e + a <= hi]
    inner_left = left[:, left[0] == hi - a] + a
    inner_right = right[:, right[0] == lo - a] + a
    return spans, inner_left, inner_right


def _one_at_a_time(
    Z: np.ndarray, limit: list[float], starts: np.ndarray, watch: hcc_walls.Watch | None = None
) -> list[tuple[int, int]]:
    """HCC's heap loop from the partition ``starts`` to the end, telling ``watch`` of clusters at its walls."""
    m = len(Z) - 1  # number of velocities
    stops = np.append(starts[1:], m)  # where each cluster meets the next: one past its owned rows
    sums, moments, slopes = hcc_batches.partition_sums(Z, starts)
    # right[a]: distance from the cluster starting at a to the next one; the
    # heap holds (distance, a) for pairs that may merge, and an entry is
    # current iff it equals right[a] (None once a has been absorbed)
    gaps = [*adjacent(slopes).tolist(), math.inf]
    heap = [(d, a) for a, stop, d in zip(starts.tolist(), stops.tolist(), gaps) if d <= limit[stop]]
    if not heap:  # nothing may merge (the batches got to the end): these are the clusters
        return list(zip(starts.tolist(), stops.tolist()))
    # a merged slope reads the row just past the merged cluster: always a start, or the last row
    rows: list[list[float] | None] = [None] * (m + 1)
    for i, row in zip(starts.tolist(), Z[starts].tolist()):
        rows[i] = row
    rows[m] = Z[m].tolist()
    norms = np.linalg.norm(slopes, axis=1).tolist()
    # Per cluster, over its owned rows s..e: the sum of z (total), and the sum
    # of (t - s) z with t counted from the cluster's own start s (moment).
    # A local origin keeps magnitudes near the data's.
    slope, norm, right, total, moment = [None] * m, [0.0] * m, [None] * m, [None] * m, [None] * m
    end, nxt, prv = [0] * m, [m] * m, [-1] * m
    previous = -1
    columns = zip(starts.tolist(), stops.tolist(), gaps, slopes.tolist(), norms, sums.tolist(), moments.tolist())
    for a, stop, d, v, nv, su, mo in columns:
        slope[a], norm[a], right[a], total[a], moment[a] = v, nv, d, su, mo
        end[a], nxt[a], prv[a] = stop - 1, stop, previous
        previous = a
    zero, mul, hypot = ZERO_NORM, operator.mul, math.hypot

    heapq.heapify(heap)
    pop, push = heapq.heappop, heapq.heappush
    watched = watch.at.tolist() if watch is not None else None
    while heap:
        d, a = pop(heap)
        if right[a] != d:
            continue  # stale: the pair changed since this entry was pushed
        b = nxt[a]
        if d > limit[b]:
            continue  # stale, though equal in value: a's neighbour changed to one it may not merge with
        # merge b into a: b's rows sit na steps after a's origin
        e = end[b]
        na = b - a  # rows a owns: a..b-1
        n = e - a + 1
        sa, sb = total[a], total[b]
        mo = [p + q + na * y for p, q, y in zip(moment[a], moment[b], sb)]
        su = [x + y for x, y in zip(sa, sb)]
        scale = 12.0 / ((n + 1) * n * (n + 2))
        h = n / 2.0
        # slope of rows s..e+1: sum of (t - centre) z over them, over sum of (t - centre)^2
        s = [(p + h * (r - q)) * scale for p, q, r in zip(mo, su, rows[e + 1])]
        ns = hypot(*s)
        total[a], moment[a], end[a], slope[a], norm[a] = su, mo, e, s, ns
        right[b] = total[b] = moment[b] = slope[b] = None  # retire the absorbed cluster
        if watched is not None:
            if watched[e + 1]:
                watch.left.append((e + 1, a))
            if watched[a]:
                watch.right.append((a, e))
        after = nxt[b]
        nxt[a] = after
        if after < m:
            prv[after] = a
            nc = norm[after]
            d = 1.0 if ns < zero or nc < zero else 1.0 - sum(map(mul, s, slope[after])) / (ns * nc)
            right[a] = d
            if d <= limit[after]:
                push(heap, (d, a))
        else:
            right[a] = math.inf
        before = prv[a]
        if before >= 0:
            nc = norm[before]
            d = 1.0 if ns < zero or nc < zero else 1.0 - sum(map(mul, slope[before], s)) / (nc * ns)
            right[before] = d
            if d <= limit[a]:
                push(heap, (d, before))

    out = []
    s = 0
    while s < m:
        out.append((s, end[s] + 1))
        s = nxt[s]
    return out


def boundaries(Z: np.ndarray, threshold: float | np.ndarray = 1.0, start: np.ndarray | None = None) -> np.ndarray:
    """HCC boundaries of a reduced trajectory ``Z`` (frames x k): the last row of every cluster but the last."""
    return np.array([last for _, last in clusters(Z, threshold, start)[:-1]], dtype=np.int64)
