"""Hierarchical cosine clustering, HCC (step 5 of the paper).

Every velocity starts as its own cluster.  The adjacent pair with the
smallest cosine distance (lowest position on ties) is merged while that
distance is <= 1; when every adjacent distance exceeds 1 (an angle above
90 degrees) the clusters are the motion primitives.

A cluster is a run of velocities ``s..e``; it covers rows ``s..e+1`` and its
vector is the least-squares slope of those rows against the row index.

Speed: a heap of adjacent-pair distances with lazy invalidation gives
O(n log n) merges, and each cluster keeps centred sufficient statistics of
the rows it *owns* (``s..e``; row ``e+1`` belongs to the next cluster), so a
merge and a slope each cost O(k).  Centred statistics combine without the
cancellation that raw prefix sums of ``t * z`` suffer on long takes.
:mod:`.hcc_naive` is the literal transcription used as the test oracle.
"""

from __future__ import annotations

import heapq
import math
import operator

import numpy as np

from .checks import as_trajectory
from .cosine import ZERO_NORM, adjacent, velocities


def clusters(Z: np.ndarray, threshold: float = 1.0) -> list[tuple[int, int]]:
    """Final clusters as ``(first_row, last_row)`` pairs covering every row of ``Z``.

    ``threshold`` is the cosine distance up to which adjacent clusters merge
    (1.0, a right angle, in the paper).
    """
    Z = as_trajectory(Z, name="Z")
    rows = Z.tolist()
    m = len(rows) - 1  # number of velocities, i.e. of initial clusters
    V = velocities(Z)
    slope = V.tolist()
    norm = np.linalg.norm(V, axis=1).tolist()
    # right[a]: distance from the cluster starting at a to the next one; the
    # heap holds (distance, a) for distances <= threshold, and an entry is
    # current iff it equals right[a] (None once a has been absorbed)
    right = adjacent(V).tolist()
    right.append(math.inf)

    end = list(range(m))  # last owned row of the cluster starting at s
    nxt = list(range(1, m + 1))  # start of the next cluster; m past the last
    prv = list(range(-1, m - 1))
    # per cluster, over its owned rows: the sum of z, and the sum of (t - s) z
    # with t counted from the cluster's own start s (None for singletons,
    # whose sum is 0).  A local origin keeps the magnitudes near the data's.
    total = rows[:m]  # never mutated in place: merges build new lists
    moment: list[list[float] | None] = [None] * m
    zero, mul, hypot = ZERO_NORM, operator.mul, math.hypot

    heap = [(d, a) for a, d in enumerate(right[:-1]) if d <= threshold]
    heapq.heapify(heap)
    pop, push = heapq.heappop, heapq.heappush
    while heap:
        d, a = pop(heap)
        if d > threshold:
            break
        if right[a] != d:
            continue  # stale: the pair changed since this entry was pushed
        b = nxt[a]
        # merge b into a: b's rows sit na steps after a's origin
        e = end[b]
        na = b - a  # rows a owns: a..b-1
        n = e - a + 1
        sa, sb = total[a], total[b]
        ma, mb = moment[a], moment[b]
        if ma is None and mb is None:
            mo = [na * y for y in sb]
        elif mb is None:
            mo = [p + na * y for p, y in zip(ma, sb)]
        elif ma is None:
            mo = [q + na * y for q, y in zip(mb, sb)]
        else:
            mo = [p + q + na * y for p, q, y in zip(ma, mb, sb)]
        su = [x + y for x, y in zip(sa, sb)]
        scale = 12.0 / ((n + 1) * n * (n + 2))
        h = n / 2.0
        # slope of rows s..e+1: sum of (t - centre) z over them, over sum of (t - centre)^2
        s = [(p + h * (r - q)) * scale for p, q, r in zip(mo, su, rows[e + 1])]
        ns = hypot(*s)
        total[a], moment[a], end[a], slope[a], norm[a] = su, mo, e, s, ns
        right[b] = total[b] = moment[b] = slope[b] = None  # retire the absorbed cluster
        after = nxt[b]
        nxt[a] = after
        if after < m:
            prv[after] = a
            nc = norm[after]
            d = 1.0 if ns < zero or nc < zero else 1.0 - sum(map(mul, s, slope[after])) / (ns * nc)
            right[a] = d
            if d <= threshold:
                push(heap, (d, a))
        else:
            right[a] = math.inf
        before = prv[a]
        if before >= 0:
            nc = norm[before]
            d = 1.0 if ns < zero or nc < zero else 1.0 - sum(map(mul, slope[before], s)) / (nc * ns)
            right[before] = d
            if d <= threshold:
                push(heap, (d, before))

    out = []
    s = 0
    while s < m:
        out.append((s, end[s] + 1))
        s = nxt[s]
    return out


def boundaries(Z: np.ndarray, threshold: float = 1.0) -> np.ndarray:
    """HCC boundaries of a reduced trajectory ``Z`` (frames x k): the last row of every cluster but the last."""
    return np.array([last for _, last in clusters(Z, threshold)[:-1]], dtype=np.int64)
