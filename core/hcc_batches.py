"""HCC's merges in exact vectorised batches: the fast first phase of :mod:`.hcc`.

HCC merges the adjacent pair with the smallest distance, one at a time.  Its
merge order holds long runs of merges that only use distances already known
when the run starts, and such a run can be done at once with numpy.  Each
batch here

1. takes the smallest distances (every tie included) in the order HCC takes
   them, smallest first and lowest position on ties;
2. sets aside, in that order, every pair that shares a cluster with an
   earlier accepted one (HCC would find it stale);
3. merges every accepted pair and computes the distances each merge creates,
   with its neighbours as they stand at that moment of HCC's order;
4. commits the longest prefix of accepted merges that no created distance,
   while it is still current, undercuts (a tie counts as undercutting).

Up to that prefix HCC's own order would make exactly these merges, so the
clusters are identical.  Where walls (rows nothing merges across) split the
take, the parts are independent and each commits its own longest prefix.
Late in a take runs get short (the created distances keep undercutting), a
batch then costs more than it saves, and :func:`merge` returns the partition
it has reached for :mod:`.hcc`'s heap loop to finish.

State lives in arrays indexed by a cluster's first velocity ``a``: sums over
the rows the cluster owns (``a..e``; row ``e + 1`` belongs to the next one) of
``z`` and of ``(t - a) z``, its slope and the slope's norm, its last velocity,
its neighbours, and ``key[a]``, the distance to the next cluster if they may
merge (else inf).  Only the smallest keys are scanned each batch: a pool holds
every key below ``tau``, refilled from the whole array when it runs low.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from .cosine import adjacent, distance_with_norms

#: takes shorter than this go straight to the heap loop: their runs are too short to pay for batches
MIN_ROWS = 2000
#: stop batching once a moving average of committed merges per batch falls below this
MIN_BATCH = 12
_FIRST_WANT = 128  # candidates in the first batch
_MAXF = float(np.finfo(np.float64).max)
_UNCUT = np.iinfo(np.int64).max
#: a limit below this is never met (a cosine distance is at least 0, up to rounding): a wall
NEVER = -1e-6


class Watcher(Protocol):
    """Told of merges as they are committed: the first and last velocity of each new cluster."""

    def merged(self, firsts: np.ndarray, lasts: np.ndarray) -> None: ...


def partition_sums(Z: np.ndarray, starts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per cluster of the partition ``starts``: sum of ``z`` and of ``(t - s) z`` over its owned rows, and its slope."""
    m = len(Z) - 1
    stops = np.append(starts[1:], m)
    sizes = stops - starts
    if sizes.max() == 1:  # singletons: the slope of a single velocity is itself
        return Z[:m], np.zeros_like(Z[:m]), np.diff(Z, axis=0)
    sums = np.add.reduceat(Z[:m], starts, axis=0)
    moments = np.add.reduceat(Z[:m] * (np.arange(m) - np.repeat(starts, sizes))[:, None], starts, axis=0)
    # least-squares slope of rows s..stop: sum of (t - centre) z over sum of (t - centre)^2
    scale = 12.0 / ((sizes + 1) * sizes * (sizes + 2))
    slopes = (moments + sizes[:, None] / 2.0 * (Z[stops] - sums)) * scale[:, None]
    return sums, moments, slopes


def _run_lengths(b: np.ndarray) -> np.ndarray:
    """Length of the run of Trues ending at each index of ``b``."""
    c = np.add.accumulate(b, dtype=np.intp)
    return c - np.maximum.accumulate(np.where(b, 0, c))


def _first_come(by_pos: np.ndarray, rank: np.ndarray, nxt: np.ndarray) -> np.ndarray:
    """Which pairs ``(a, nxt[a])``, taken in HCC's order, share no cluster with an earlier taken one.

    ``by_pos`` holds the candidate pairs by position and ``rank[j]`` is the
    place of ``by_pos[j]`` in HCC's order; the answer is a mask in that order.
    Conflicts only join neighbouring pairs, so the candidates form paths, and
    on a path the greedy choice has a closed form: a pair is taken iff the
    chains of ever-earlier pairs leading away from it on each side both have
    even length (the far end of a chain is taken, the next one not, ...).
    """
    L = by_pos.size
    adj = nxt[by_pos[:-1]] == by_pos[1:]
    earlier = rank[:-1] < rank[1:]
    # one pass for both sides: chains leading left in b[:L], chains leading right reversed in b[L:]
    b = np.zeros(2 * L, bool)
    b[1:L] = adj & earlier
    b[2 * L - 1 : L : -1] = adj & ~earlier
    chains = _run_lengths(b)
    taken = np.empty(L, bool)
    taken[rank] = ((chains[:L] | chains[2 * L - 1 : L - 1 : -1]) & 1) == 0
    return taken


def _committed_by_part(
    part: np.ndarray, reach: np.ndarray, until: np.ndarray, rk: np.ndarray, cut: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Ranks of the merges to commit when each part stops at its own first undercut.

    ``part[i]`` is merge i's part; a created distance (left sides, then right
    sides) would undercut from merge ``reach`` on and is current until merge
    ``until``, both counted over all parts.  Its own part's first merge at or
    after ``reach`` is where that part stops, and cutting the part at
    ``reach`` itself commits the same merges: none of the part lies in
    between, and when the part has no merge left it is cut nowhere either way.
    (A neighbour's merge, which ends ``until``, is in the same part: across a
    wall no distance is current.)  ``cut`` is scratch, one entry per part.
    Returns the committed ranks and a mask over ranks ``0..K`` (entry ``K`` spare).
    """
    K = part.size
    bad = np.flatnonzero(reach <= until)
    done = np.ones(K + 1, bool)
    if bad.size:
        where = part.take(bad % K)
        np.minimum.at(cut, where, reach.take(bad))
        done[:K] = rk < cut[part]
        cut[where] = _UNCUT
    return np.flatnonzero(done[:K]), done


def merge(
    Z: np.ndarray, limit: np.ndarray, starts: np.ndarray, min_batch: float = MIN_BATCH, watch: Watcher | None = None
) -> np.ndarray:
    """Run HCC's merges in batches from the partition ``starts``; return the partition reached.

    ``limit[row]`` is the largest distance at which two clusters meeting at
    ``row`` may merge.  A limit below ``NEVER`` at a cluster boundary is a
    wall: nothing merges across it, so the parts between walls are
    independent and each commits up to its own first undercut.  The result
    is, within every part, a partition HCC passes through, so continuing from
    it one merge at a time gives HCC's clusters.  ``watch`` is told of every
    committed merge.
    """
    Z = np.ascontiguousarray(Z)  # row gathers (take) would copy a strided Z every batch
    n, k = Z.shape
    m = n - 1
    limit = limit.copy()
    limit[0] = limit[m] = -np.inf  # no two clusters meet at the first or last row
    stops = np.append(starts[1:], m)
    sums = np.zeros((m + 1, 2 * k))  # row a: sum of z | sum of (t - a) z; row m is a blank sentinel
    vecs = np.zeros((m + 1, k + 1))  # row a: slope | its norm
    if starts.size == m:  # single velocities, written in place: long takes need the memory
        sums[:m, :k] = Z[:m]
        slopes = np.subtract(Z[1:], Z[:-1], out=vecs[:m, :k])
    else:
        S, M, slopes = partition_sums(Z, starts)
        sums[starts, :k], sums[starts, k:] = S, M
        vecs[starts, :k] = slopes
    vecs[starts, k] = np.sqrt(np.einsum("ij,ij->i", slopes, slopes))
    gaps = np.append(adjacent(slopes), np.inf)
    gaps[gaps > limit[stops]] = np.inf
    key = np.full(m + 1, np.inf)
    key[starts] = gaps
    end = np.zeros(m + 1, np.int64)
    end[starts] = stops - 1
    nxt = np.full(m + 1, m, np.int64)
    nxt[starts] = stops
    prv = np.full(m + 1, -1, np.int64)
    prv[starts[1:]] = starts[:-1]
    count = np.arange(m + 3, dtype=np.float64)
    with np.errstate(divide="ignore"):
        factor = 12.0 / ((count + 1) * count * (count + 2))  # slope over n rows: 12 / ((n+1) n (n+2))
    half_factor = np.stack([count / 2.0, factor], axis=1)
    # parts between walls: part[a] numbers the part a cluster starting at a lies in
    walled = np.zeros(m + 1, bool)
    walled[starts[1:]] = limit[starts[1:]] < NEVER
    part = np.cumsum(walled) if np.count_nonzero(walled) else None
    if part is not None:
        cut = np.full(int(part[-1]) + 1, _UNCUT)  # per part: its first undercut merge in this batch (scratch)

    none = m + 2  # "not in this batch" in the rank scratch array
    rank = np.full(m + 1, none, np.int64)  # scratch: the batch rank of the merge each cluster takes part in
    ar = np.arange(m + 2)
    inpool = np.zeros(m + 1, bool)
    pool = np.empty(0, np.int64)
    tau = -np.inf
    want = _FIRST_WANT  # candidates per batch, adapted to what the last batch committed
    rate = 2.0 * MIN_BATCH  # a moving average of merges committed per batch
    inf = np.inf
    while rate >= min_batch:
        kp = key[pool]
        if pool.size > 8 * want:  # mostly stale entries: compact
            keep = kp < tau
            inpool[pool[~keep]] = False
            pool, kp = pool[keep], kp[keep]
        cval = np.partition(kp, want - 1)[want - 1] if pool.size > want else (kp.max() if pool.size else inf)
        if cval >= tau:
            if tau == inf:  # the pool holds every finite key
                cval = _MAXF
            else:  # fewer than `want` keys below tau: refill from the whole array
                live = np.flatnonzero(key < inf)
                if live.size == 0:
                    break
                inpool[pool] = False
                size = 4 * want
                if live.size <= size:
                    pool, tau = live, inf
                else:
                    kl = key[live]
                    t = np.partition(kl, size)[size]
                    pool, tau = live[kl <= t], np.nextafter(t, inf)
                inpool[pool] = True
                continue
        sel = kp <= cval
        if not np.count_nonzero(sel):
            break
        by_pos = np.sort(pool[sel])
        kb = key[by_pos]
        order = np.argsort(kb, kind="stable")  # HCC's order: distance, then position
        cand, ck = by_pos[order], kb[order]

        # 2. in that order a pair is stale once a pair sharing one of its clusters has merged
        rank[cand] = ar[: order.size]  # (the rank scratch, reset below)
        acc = _first_come(by_pos, rank[by_pos], nxt)
        rank[by_pos] = none
        A, D = cand[acc], ck[acc]
        K = A.size

        # 3. merge b into a: b's rows sit (b - a) steps after a's origin
        B = nxt[A]
        E = end[B]
        SB = sums.take(B, axis=0)
        Sn = sums.take(A, axis=0) + SB
        Sn[:, k:] += (B - A)[:, None] * SB[:, :k]
        rows = E - A + 1
        new = np.empty((K, k + 1))
        sl = new[:, :k]
        past = Z.take(E + 1, axis=0)  # the row just past the merged cluster
        hf = half_factor.take(rows, axis=0)
        np.multiply(Sn[:, k:] + hf[:, :1] * (past - Sn[:, :k]), hf[:, 1:], out=sl)
        new[:, k] = np.sqrt(np.einsum("ij,ij->i", sl, sl))
        # the distances merge i creates: left neighbour (L, i) and right (i, R), each
        # against the neighbour's merged slope if that neighbour merged earlier in the batch
        rk = ar[:K]
        # (a left neighbour can only be some merge's b, a right one only some merge's a:
        # anything else would share a cluster with merge i)
        rank[A] = rk
        rank[B] = rk
        Lf, Rg = prv[A], nxt[B]
        LR = np.concatenate([Lf, Rg])
        idx = rank[LR]  # the neighbour's own merge in this batch, if any
        rank[A] = none
        rank[B] = none
        rk2 = np.concatenate([rk, rk])
        other = vecs.take(LR, axis=0)
        earlier = idx < rk2
        if np.count_nonzero(earlier):
            other[earlier] = new.take(idx[earlier], axis=0)
        mine = np.concatenate([new, new])
        d = distance_with_norms(other[:, :k], other[:, k], mine[:, :k], mine[:, k])
        d[d > limit[np.concatenate([A, Rg])]] = inf  # may not merge (or no neighbour: limit -inf)

        # 4. a created distance is current from its merge until that neighbour merges
        reach = np.maximum(np.searchsorted(D, d), rk2 + 1)  # first later merge it would undercut
        until = np.where(idx > rk2, np.minimum(idx, K - 1), K - 1)
        if part is None:
            bad = reach <= until
            Lc = int(reach[bad].min()) if np.count_nonzero(bad) else K
            c = slice(0, Lc)
            done = ar[: K + 1] < Lc
        else:  # the same in every part, with that part's merges only
            c, done = _committed_by_part(part[A], reach, until, rk, cut)
            Lc = c.size
        done[K] = False  # rank K: "no merge in this batch"

        a_c, b_c, E_c, after = A[c], B[c], E[c], Rg[c]
        sums[a_c] = Sn[c]
        vecs[a_c] = new[c]
        end[a_c] = E_c
        nxt[a_c] = after
        prv[after] = a_c
        key[b_c] = inf
        # each side's final distance is the last one created there by a committed merge
        il, ir, rc = idx[:K][c], idx[K:][c], rk[c]
        dl, dr = d[:K], d[K:]
        key[a_c] = np.where((ir > rc) & done[np.minimum(ir, K)], dl[np.minimum(ir, K - 1)], dr[c])
        before = prv[a_c]
        key[before] = np.where((il > rc) & done[np.minimum(il, K)], dr[np.minimum(il, K - 1)], dl[c])
        key[m] = inf  # `before` is -1 for the first cluster
        if watch is not None:
            watch.merged(a_c, E_c)
        touched = np.concatenate([a_c, before])
        fresh = touched[(key[touched] < tau) & ~inpool[touched]]
        if fresh.size:
            inpool[fresh] = True
            pool = np.concatenate([pool, fresh])
        want = min(max(256, 2 * Lc), 1 << 15)
        rate = 0.75 * rate + 0.25 * Lc
    # a live cluster is its left neighbour's next (retired ones keep stale links)
    later = np.arange(1, m)
    return np.r_[0, later[nxt[prv[later]] == later]]
