"""Hierarchical cosine clustering, HCC (step 5 of the paper).

Every velocity starts as its own cluster.  The adjacent pair with the
smallest cosine distance (lowest position on ties) is merged while that
distance is <= 1; when every adjacent distance exceeds 1 (an angle above
90 degrees) the clusters are the motion primitives.

A cluster is a run of velocities ``s..e``; it covers rows ``s..e+1`` and its
vector is the least-squares slope of those rows against the row index.  The
row where two clusters meet is the boundary between them.

One heap loop does every merge: a heap of adjacent-pair distances with lazy
invalidation, O(n log n) merges, each O(k) from two sums per cluster over
the rows it owns (``s..e``; row ``e+1`` belongs to the next cluster): of
``z``, and of ``(t - s) z`` with time counted from the cluster's own first
row, which keeps the sums near the data's magnitude on long takes.

HCC's merge order does not depend on where it stops, so running the loop
until one cluster is left gives the whole hierarchy at once: a row's
*level* is the largest distance merged up to and including the merge that
removed it as a boundary, and the row is a boundary at threshold ``t``
exactly when its level is above ``t`` (:func:`levels`).
"""

from __future__ import annotations

import gc
import heapq
import itertools
import math

import numpy as np

from .checks import as_trajectory
from .cosine import adjacent, between, norm, norms


def _limits(threshold: float | np.ndarray, n: int) -> list[float]:
    if np.ndim(threshold) == 0:
        return [float(threshold)] * n
    limits = np.asarray(threshold, dtype=np.float64)
    if limits.shape != (n,):
        raise ValueError(f"threshold must be a number or one value per row ({n}), got shape {limits.shape}")
    return limits.tolist()


def _starts(n: int, start: np.ndarray | None) -> list[int]:
    if start is None:
        return list(range(n - 1))
    starts = np.unique(np.asarray(start, dtype=np.int64))
    if starts.size == 0 or starts[0] != 0 or starts[-1] >= n - 1:
        raise ValueError(f"start rows must begin at 0 and lie below {n - 1}")
    return starts.tolist()


def _slope(total: list[float], moment: list[float], last_row: list[float], n: int) -> list[float]:
    """Least-squares slope of the ``n + 1`` rows from sums over the first ``n`` and the row after them.

    Over rows ``t = 0..n`` (local time) with centre ``h = n / 2``: the sum of
    ``(t - h) z`` is ``moment + h (z_n - total)``, divided by the sum of
    ``(t - h)^2``, ``n (n + 1) (n + 2) / 12``.  On integer-valued rows both are
    exact, so the slope is one correctly rounded division (as in the oracle).
    """
    h = n / 2.0
    den = n * (n + 1) * (n + 2) / 12.0
    return [(m + h * (z - t)) / den for m, t, z in zip(moment, total, last_row)]


def _sums(Z: np.ndarray, starts: list[int]) -> tuple[list, list, np.ndarray]:
    """Per cluster starting at each of ``starts``: the sums over its owned rows (as lists) and its slope."""
    m = len(Z) - 1
    first = np.asarray(starts)
    lengths = np.diff(np.append(first, m))
    local = np.arange(m) - np.repeat(first, lengths)  # time from each cluster's own first row
    totals = np.add.reduceat(Z[:m], first, axis=0)
    moments = np.add.reduceat(local[:, None] * Z[:m], first, axis=0)
    totals, moments = totals.tolist(), moments.tolist()
    # a single velocity is its own slope (what _slope gives for n = 1, bit for bit); longer clusters are fitted
    slopes = Z[first + 1] - Z[first]
    for i in np.flatnonzero(lengths > 1).tolist():
        slopes[i] = _slope(totals[i], moments[i], Z[first[i] + lengths[i]].tolist(), int(lengths[i]))
    return totals, moments, slopes


def slopes(Z: np.ndarray, edges: list[int]) -> np.ndarray:
    """Least-squares slope of each segment ``edges[i]..edges[i+1]`` of ``Z`` (rows), as HCC computes them."""
    return _sums(np.asarray(Z, dtype=np.float64), list(edges[:-1]))[2]


def _merge(Z: np.ndarray, limit: list[float], starts: list[int]) -> tuple[np.ndarray, list[int]]:
    """:func:`_loop` with the cyclic garbage collector paused: the loop makes no cycles, only many small
    lists, whose collections would cost a quarter of the time on long takes."""
    paused = gc.isenabled()
    gc.disable()
    try:
        return _loop(Z, limit, starts)
    finally:
        if paused:
            gc.enable()


def _loop(Z: np.ndarray, limit: list[float], starts: list[int]) -> tuple[np.ndarray, list[int]]:
    """Run HCC from the clusters beginning at ``starts`` until nothing may merge.

    ``limit[r]`` is the largest distance at which the two clusters meeting
    at row ``r`` may merge (all ``inf``: the loop ends with one cluster).
    Returns every row's level (``inf`` where it is still a boundary, 0 where
    it never was one) and the rows that are still boundaries.
    """
    n = len(Z)
    m = n - 1  # velocities
    rows = Z.tolist()
    stops = [*starts[1:], m]
    # per cluster, at its first velocity a: the sums over the rows it owns, its slope and its length, the next
    # cluster's start (m past the last; the cluster owns rows a..nxt[a]-1) and the previous one's start (-1)
    # (the first slopes, lengths and distances come from cosine's array forms, equal to the loop's bit for bit)
    # right[a]: distance from cluster a to the next; a heap entry (d, a) is current iff right[a] == d
    total: list = [None] * m
    moment: list = [None] * m
    slope: list = [None] * m
    length, right = [0.0] * m, [None] * m
    nxt, prv = [m] * m, [-1] * m
    sums, moments, first_slopes = _sums(Z, starts)
    gaps = [*adjacent(first_slopes).tolist(), None]
    columns = (sums, moments, first_slopes.tolist(), norms(first_slopes).tolist(), gaps)
    heap = []
    for previous, a, b, t, mo, v, nv, d in zip([-1, *starts], starts, stops, *columns):
        total[a], moment[a], slope[a], length[a], right[a] = t, mo, v, nv, d
        nxt[a], prv[a] = b, previous
        if b < m and d <= limit[b]:
            heap.append((d, a))
    heapq.heapify(heap)
    level = [0.0] * n
    for b in stops[:-1]:
        level[b] = math.inf
    top = 0.0  # the largest distance merged so far
    pop, push, fit, dist, size = heapq.heappop, heapq.heappush, _slope, between, norm
    while heap:
        d, a = pop(heap)
        if right[a] != d:
            continue  # stale: the pair changed since this entry was pushed
        b = nxt[a]
        if d > limit[b]:
            continue  # stale, though equal in value: a's neighbour changed to one it may not merge with
        if d > top:
            top = d
        level[b] = top
        # merge b into a: b's rows sit b - a steps after a's origin
        after, shift, tb = nxt[b], b - a, total[b]
        moment[a] = [p + q + shift * y for p, q, y in zip(moment[a], moment[b], tb)]
        total[a] = [x + y for x, y in zip(total[a], tb)]
        s = slope[a] = fit(total[a], moment[a], rows[after], after - a)
        ns = length[a] = size(s)
        right[b] = None  # b is absorbed: its heap entries are stale
        nxt[a] = after
        if after < m:
            prv[after] = a
            d = right[a] = dist(s, ns, slope[after], length[after])
            if d <= limit[after]:
                push(heap, (d, a))
        else:
            right[a] = None
        before = prv[a]
        if before >= 0:
            d = right[before] = dist(slope[before], length[before], s, ns)
            if d <= limit[a]:
                push(heap, (d, before))
    out, a = [], 0
    while nxt[a] < m:
        a = nxt[a]
        out.append(a)
    return np.array(level), out


def levels(Z: np.ndarray, start: np.ndarray | None = None, walls: np.ndarray | None = None) -> np.ndarray:
    """Every row's level in cosine-distance units (0..2): the row is a boundary at ``t`` iff its level is > ``t``.

    Rows 0 and ``len(Z) - 1`` are never boundaries (level 0).  ``start`` (first
    rows of clusters, from 0) begins from coarser clusters than single
    velocities, and rows of ``start`` also in ``walls`` are never merged
    (level ``inf``): both for HCC+, the paper's HCC uses neither.
    """
    Z = as_trajectory(Z, name="Z")
    limit = [math.inf] * len(Z)
    for row in [] if walls is None else np.asarray(walls, dtype=np.int64).tolist():
        limit[row] = -1.0
    level, _ = _merge(Z, limit, _starts(len(Z), start))
    return level


def boundaries(Z: np.ndarray, threshold: float | np.ndarray = 1.0, start: np.ndarray | None = None) -> np.ndarray:
    """HCC boundaries of a reduced trajectory ``Z`` (frames x k): the rows where final clusters meet.

    ``threshold`` is the cosine distance up to which adjacent clusters merge
    (1.0, a right angle, in the paper), or one value per row for the pair of
    clusters meeting there.  ``start`` (first rows of clusters, from 0)
    begins from coarser clusters than single velocities.  Per-row thresholds
    and ``start`` are for HCC+; the paper's HCC uses neither.
    """
    Z = as_trajectory(Z, name="Z")
    _, rows = _merge(Z, _limits(threshold, len(Z)), _starts(len(Z), start))
    return np.array(rows, dtype=np.int64)


def clusters(
    Z: np.ndarray, threshold: float | np.ndarray = 1.0, start: np.ndarray | None = None
) -> list[tuple[int, int]]:
    """Final clusters as ``(first_row, last_row)`` pairs covering every row of ``Z``; see :func:`boundaries`."""
    Z = as_trajectory(Z, name="Z")
    edges = [0, *boundaries(Z, threshold, start).tolist(), len(Z) - 1]
    return list(itertools.pairwise(edges))
