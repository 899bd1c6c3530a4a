"""An exact batched HCC: a prototype for future speed work, measured against core.hcc.

    .venvs/dev/bin/python bench/hcc_batched.py

The merge order of HCC holds long runs of merges that only use distances
already known when the run starts (bench/merge_runs.py).  Each step here pops
the smallest valid heap entries, sets aside those sharing a cluster with an
earlier one (they are stale once that merges), computes every merged slope
and every distance the merges create, as they stand at the moment of each
merge, with numpy, and commits the longest prefix that no created distance
undercuts (a tie counts as undercutting).  Up to that prefix the order is the
sequential one, so the boundaries are identical; main() checks that against
the oracle and times both versions.
"""

from __future__ import annotations

import heapq
import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE.parent), str(HERE)]

import speed  # noqa: E402

import core  # noqa: E402
from core import hcc, hcc_naive  # noqa: E402
from core.checks import as_trajectory  # noqa: E402
from core.cosine import ZERO_NORM, adjacent  # noqa: E402


def _dist(a: np.ndarray, na: np.ndarray, b: np.ndarray, nb: np.ndarray) -> np.ndarray:
    """Row-wise cosine distance from precomputed norms; 1 where either norm is ~0."""
    ok = (na >= ZERO_NORM) & (nb >= ZERO_NORM)
    d = np.ones(len(na))
    d[ok] = 1.0 - np.einsum("ij,ij->i", a[ok], b[ok]) / (na[ok] * nb[ok])
    return d


def clusters(Z: np.ndarray, threshold: float | np.ndarray = 1.0, start=None) -> list[tuple[int, int]]:
    """Same contract as :func:`core.hcc.clusters`."""
    Z = as_trajectory(Z, name="Z")
    n, k = Z.shape
    m = n - 1
    limit = np.broadcast_to(np.asarray(threshold, dtype=np.float64), (n,)).copy()
    if start is None:
        starts = np.arange(m)
    else:
        starts = np.unique(np.asarray(start, dtype=np.int64))
    stops = np.append(starts[1:], m)
    S0 = np.zeros((m, k))
    S1 = np.zeros((m, k))
    if start is None:
        S0[:] = Z[:m]
        slopes = np.diff(Z, axis=0)
    else:
        sizes = stops - starts
        S0[starts] = np.add.reduceat(Z[:m], starts, axis=0)
        S1[starts] = np.add.reduceat(Z[:m] * (np.arange(m) - np.repeat(starts, sizes))[:, None], starts, axis=0)
        h = sizes[:, None] / 2.0
        slopes = (S1[starts] + h * (Z[stops] - S0[starts])) * (12.0 / ((sizes + 1) * sizes * (sizes + 2)))[:, None]
    slope = np.zeros((m, k))
    slope[starts] = slopes
    norm = np.zeros(m)
    norm[starts] = np.linalg.norm(slopes, axis=1)
    gaps = np.append(adjacent(slopes), math.inf)
    right = np.full(m, np.nan)
    right[starts] = gaps
    end = np.zeros(m, dtype=np.int64)
    end[starts] = stops - 1
    nxt = np.full(m, m, dtype=np.int64)
    nxt[starts] = stops
    prv = np.full(m, -1, dtype=np.int64)
    prv[starts[1:]] = starts[:-1]
    rank_a = np.full(m + 1, -1, dtype=np.int64)  # scratch: rank of a cluster as the left member of a batch merge
    rank_b = np.full(m + 1, -1, dtype=np.int64)  # ... as the right member
    ok0 = gaps <= limit[stops]
    heap = list(zip(gaps[ok0].tolist(), starts[ok0].tolist()))
    heapq.heapify(heap)
    pop, push = heapq.heappop, heapq.heappush
    # list mirrors for the scalar reads of the heap loop (numpy scalar access is slow)
    right_l, nxt_l, lim_l = right.tolist(), nxt.tolist(), limit.tolist()  # the heap loop reads these
    batch = 16
    while heap:
        acc_a, acc_d, aside = [], [], []
        used = set()
        while heap and len(acc_a) < batch:
            d, a = pop(heap)
            if right_l[a] != d:
                continue
            b = nxt_l[a]
            if d > lim_l[b]:
                continue
            if a in used or b in used:
                aside.append((d, a))
                continue
            used.add(a)
            used.add(b)
            acc_a.append(a)
            acc_d.append(d)
        K = len(acc_a)
        if K == 0:
            break
        A = np.array(acc_a)
        B = nxt[A]
        D = np.array(acc_d)
        E = end[B]
        na = (B - A)[:, None].astype(np.float64)
        nn = E - A + 1
        S0n = S0[A] + S0[B]
        S1n = S1[A] + S1[B] + na * S0[B]
        h = (nn / 2.0)[:, None]
        scale = (12.0 / ((nn + 1) * nn * (nn + 2)))[:, None]
        sl = (S1n + h * (Z[E + 1] - S0n)) * scale
        nr = np.linalg.norm(sl, axis=1)
        ranks = np.arange(K)
        rank_a[A] = ranks
        rank_b[B] = ranks
        # distances created by each merge with its neighbours as they stand at that moment
        Lft = prv[A]
        has_l = Lft >= 0
        il = np.where(has_l, rank_b[np.where(has_l, Lft, m)], -1)
        l_merged = (il >= 0) & (il < ranks)
        lvec = np.where(l_merged[:, None], sl[np.maximum(il, 0)], slope[np.maximum(Lft, 0)])
        lnorm = np.where(l_merged, nr[np.maximum(il, 0)], norm[np.maximum(Lft, 0)])
        lval = _dist(lvec, lnorm, sl, nr)
        l_until = np.where(l_merged | (il < 0), K, il)
        Rgt = nxt[B]
        has_r = Rgt < m
        ir = np.where(has_r, rank_a[np.where(has_r, Rgt, m)], -1)
        r_merged = (ir >= 0) & (ir < ranks)
        rvec = np.where(r_merged[:, None], sl[np.maximum(ir, 0)], slope[np.minimum(Rgt, m - 1)])
        rnorm = np.where(r_merged, nr[np.maximum(ir, 0)], norm[np.minimum(Rgt, m - 1)])
        rval = _dist(sl, nr, rvec, rnorm)
        r_until = np.where(r_merged | (ir < 0), K, ir)
        v = np.concatenate([lval[has_l], rval[has_r]])
        times = np.concatenate([ranks[has_l], ranks[has_r]])
        until = np.concatenate([l_until[has_l], r_until[has_r]])
        first = np.maximum(np.searchsorted(D, v, "left"), times + 1)
        bad = first <= np.minimum(until, K - 1)
        Lc = int(first[bad].min()) if bad.any() else K
        rank_a[A] = -1
        rank_b[B] = -1
        # commit the first Lc merges
        a_c, b_c = A[:Lc], B[:Lc]
        S0[a_c] = S0n[:Lc]
        S1[a_c] = S1n[:Lc]
        slope[a_c] = sl[:Lc]
        norm[a_c] = nr[:Lc]
        end[a_c] = E[:Lc]
        after = nxt[b_c]
        nxt[a_c] = after
        live_after = after < m
        prv[after[live_after]] = a_c[live_after]
        for a, b, nx in zip(a_c.tolist(), b_c.tolist(), after.tolist()):
            right_l[b] = None
            nxt_l[a] = nx
        before = prv[a_c]
        xs = np.unique(np.concatenate([a_c, before[before >= 0]]))
        ys = nxt[xs]
        live = ys < m
        for x in xs[~live].tolist():
            right_l[x] = math.inf
        xs, ys = xs[live], ys[live]
        dv = _dist(slope[xs], norm[xs], slope[ys], norm[ys])
        ok = dv <= limit[ys]
        for x, d in zip(xs.tolist(), dv.tolist()):
            right_l[x] = d
        for d, x in zip(dv[ok].tolist(), xs[ok].tolist()):
            push(heap, (d, x))
        for j in range(Lc, K):
            push(heap, (acc_d[j], acc_a[j]))
        for entry in aside:
            push(heap, entry)
        batch = min(2 * K, 4096) if Lc == K else max(8, Lc + Lc // 4)
    out = []
    s = 0
    end_l, nxt_l = end.tolist(), nxt.tolist()
    while s < m:
        out.append((s, end_l[s] + 1))
        s = nxt_l[s]
    return out


def boundaries(Z: np.ndarray, threshold: float | np.ndarray = 1.0, start=None) -> np.ndarray:
    return np.array([last for _, last in clusters(Z, threshold, start)[:-1]], dtype=np.int64)


def main() -> None:
    rng = np.random.default_rng(0)
    same = 0
    for case in range(300):
        n, k = int(rng.integers(3, 300)), int(rng.integers(1, 6))
        Z = np.cumsum(rng.normal(size=(n, k)) * (rng.random((n, 1)) < 0.7), axis=0)
        limit = rng.choice([-1.0, 0.3, 1.0, 2.0], size=n, p=[0.1, 0.2, 0.6, 0.1]) if case % 3 == 0 else 1.0
        same += np.array_equal(boundaries(Z, limit), hcc_naive.boundaries(Z, limit))
    print(f"identical to the oracle on {same} of 300 random trajectories")
    X, fps = speed.cmu_take("euler")
    takes = [("CMU 6250 x 93 (reduced)", core.segment(X, fps).trajectory)]
    takes += [(f"smooth {n:,} x 8", speed.smooth_trajectory(n)) for n in (10_000, 100_000)]
    for name, Z in takes:
        reps = 5 if len(Z) <= 10_000 else 1
        t_batched, got = speed.median_time(reps, boundaries, Z)
        t_heap, want = speed.median_time(reps, hcc.boundaries, Z)
        assert np.array_equal(got, want)
        print(f"{name}: batched {t_batched:.3f} s, core.hcc {t_heap:.3f} s")


if __name__ == "__main__":
    main()
