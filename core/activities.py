"""Activities: the stretches of a take in which one movement goes on (a bout of jumping jacks, a walk), and which
stretches, in one take or many, are the same activity.

A take is read as a sequence of short windows (:data:`WINDOW_S`, every
1/:data:`RATE_HZ` s), each described by the mean pose and the spread of every
column within it (the take's principal components, in the pipeline): a bout of one repeated movement keeps both steady
however long its cycle, and another movement changes them.  The cuts are the
partition of those windows that costs least, a window's cost being how unlike
(in a Gaussian kernel, :func:`change_points`) it is to the rest of its
stretch, plus :data:`PENALTY` a cut: the kernel change-point cost (Arlot,
Celisse and Harchaoui), solved exactly by dynamic programming over stretches
up to :data:`MAX_S` long.  The kernel's width is read from the take itself
(:data:`BANDWIDTH` of the median distance between its windows), so a take of
large movements and one of small ones are cut alike.

Two activities are one kind when their poses are nearly as close to each
other's as to their own (:func:`energy`, the energy statistic of Székely and
Rizzo scaled to 0..1); kinds join nearest first, on average, while that holds
within :data:`KIND_TOLERANCE`.  Two movements about one mean pose that swing other joints are told apart by
the cut but may share a kind.

Every constant was chosen on the exercise warm-ups of ``cmu_exercises``
(bench/activities.py prints the table and its neighbours).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from scipy.cluster.hierarchy import fcluster, linkage
from scipy.ndimage import uniform_filter1d
from scipy.spatial.distance import cdist, squareform

from . import periods

#: windows are read this often (Hz) ...
RATE_HZ = 10.0
#: ... each this long (seconds): the mean and spread over one second
WINDOW_S = 1.0
#: a cut costs as much as this many windows wholly unlike their stretch; 8-12 all find the exercise bouts at
#: F1 >= 0.93 at 1 s, 9-10 at 1.0, and from 10 each pick-and-place recording (one task) gets at most 3
#: activities (bench/activities.py, ``penalty_table``)
PENALTY = 10.0
#: the kernel's width, as a share of the median distance between a take's windows
BANDWIDTH = 0.5
#: the shortest activity (seconds)
MIN_S = 1.0
#: the longest stretch the partition considers (seconds): a longer bout is cut, and its pieces are one activity
#: again when they are of one kind
MAX_S = 30.0
#: two activities are one kind while their energy statistic is at most this on average; 0.17-0.2 find the
#: seven exercises of ``cmu_exercises`` in 8 kinds (Hamming 0.066), 0.23 joins two (bench/activities.py,
#: ``tolerance_table``)
KIND_TOLERANCE = 0.18


@dataclass(frozen=True)
class Activities:
    """A take's activities: ``boundaries`` (rows where each after the first starts), each one's ``kinds``
    (within the take) and, per activity, its poses sampled at :data:`RATE_HZ` (rows x feature columns),
    which kinds across takes compare."""

    boundaries: np.ndarray
    kinds: np.ndarray
    poses: tuple[np.ndarray, ...]


def step(fps: float) -> int:
    """Rows between two windows at ``fps``."""
    return max(1, round(fps / RATE_HZ))


def windows(F: np.ndarray, fps: float) -> np.ndarray:
    """Each window's mean and spread per column (windows x 2 columns), one every :func:`step` rows."""
    w = max(2, round(WINDOW_S * fps))
    mean = uniform_filter1d(F, w, axis=0, mode="nearest")
    spread = np.sqrt(np.maximum(uniform_filter1d(F * F, w, axis=0, mode="nearest") - mean * mean, 0.0))
    return np.hstack([mean, spread])[:: step(fps)]


#: rows of the kernel band computed in one matrix product (a speed setting: the cuts do not depend on it)
KERNEL_ROWS = 64


def change_points(W: np.ndarray, penalty: float | None = None, min_len: int = 10, max_len: int = 600) -> np.ndarray:
    """Where the least-cost partition of windows ``W`` cuts (window indices, ascending): each stretch costs the
    sum of its windows' kernel distance to the stretch's mean in feature space (a Gaussian kernel of width
    :data:`BANDWIDTH` of the median distance), each cut ``penalty``; stretches are ``min_len`` to ``max_len``
    windows long (the last may be shorter than ``min_len`` only when the whole take is)."""
    penalty = PENALTY if penalty is None else penalty
    n = len(W)
    if n < 2 * min_len:
        return np.empty(0, dtype=np.int64)
    centred = W - W.mean(axis=0)
    sample = centred[:: max(1, n // 400)]
    width = BANDWIDTH * float(np.median(cdist(sample, sample)[np.triu_indices(len(sample), 1)]))
    if width <= 0:
        return np.empty(0, dtype=np.int64)
    gamma = 1.0 / (2.0 * width * width)
    best = np.full(n + 1, np.inf)
    best[0] = -penalty
    back = np.zeros(n + 1, dtype=np.int64)
    block = np.zeros(1)  # block[m]: the kernel summed over the last m windows before the current end, squared
    squares = np.sum(centred * centred, axis=1)
    band, band_rows, band_from = np.empty((0, 0)), 0, 0  # the kernel of windows [band_rows, +KERNEL_ROWS) ...
    for b in range(1, n + 1):
        lo = max(0, b - max_len)
        if b - 1 >= band_rows + len(band):  # ... with the max_len windows before each: the next rows, one product
            band_rows, band_from = b - 1, lo
            end = min(n, band_rows + KERNEL_ROWS)
            square = (squares[band_rows:end, None] + squares[None, lo:end]
                      - 2.0 * centred[band_rows:end] @ centred[lo:end].T)  # fmt: skip
            band = np.exp(-gamma * np.maximum(square, 0.0))
        k = band[b - 1 - band_rows, lo - band_from : b - band_from][::-1]  # k[m]: window b-1-m with b-1
        grown = np.empty(len(k) + 1)
        grown[0] = 0.0
        grown[1:] = block[: len(k)] + 2.0 * np.cumsum(k) - 1.0
        block = grown
        lengths = np.arange(min_len, len(k) + 1)
        if lengths.size == 0:
            continue
        cost = best[b - lengths] + lengths - block[lengths] / lengths + penalty
        i = int(np.argmin(cost))
        best[b], back[b] = cost[i], b - lengths[i]
    if not np.isfinite(best[n]):
        return np.empty(0, dtype=np.int64)
    cuts, at = [], n
    while at > 0:
        at = int(back[at])
        if at > 0:
            cuts.append(at)
    return np.array(sorted(cuts), dtype=np.int64)


def energy(A: np.ndarray, B: np.ndarray) -> float:
    """How unlike two sets of poses are, 0 (one distribution) to 1 (far apart): one minus the mean distance
    within each set over the mean distance between them (the energy statistic, scaled)."""
    return _energy(A, B, float(cdist(A, A).mean()), float(cdist(B, B).mean()))


def _energy(A: np.ndarray, B: np.ndarray, within_a: float, within_b: float) -> float:
    between = float(cdist(A, B).mean())
    if between <= 0:
        return 0.0
    return max(0.0, 1.0 - (within_a + within_b) / (2 * between))


#: kinds compare at most this many poses of an activity, evenly spaced (a minute at 10 Hz holds 600)
MOST_POSES = 64


def sampled(poses: list[np.ndarray]) -> list[np.ndarray]:
    """At most :data:`MOST_POSES` of each activity's poses, evenly spaced: all :func:`cluster` reads of them (so
    a batch can keep only these, and cluster them again with another take's)."""
    return [p[np.linspace(0, len(p) - 1, min(len(p), MOST_POSES)).round().astype(int)] for p in poses]


def cluster(poses: list[np.ndarray], tolerance: float | None = None) -> np.ndarray:
    """Kinds (from 0, in order of first appearance) of activities given as sets of poses: average linkage of
    their :func:`energy` (over at most :data:`MOST_POSES` of each), cut at ``tolerance`` (default
    :data:`KIND_TOLERANCE`)."""
    tolerance = KIND_TOLERANCE if tolerance is None else tolerance
    n = len(poses)
    if n <= 1:
        return np.zeros(n, dtype=np.int64)
    sets = sampled(poses)
    within = [float(cdist(p, p).mean()) for p in sets]
    D = np.zeros((n, n))
    for i in range(n):
        for j in range(i + 1, n):
            D[i, j] = D[j, i] = _energy(sets[i], sets[j], within[i], within[j])
    labels = fcluster(linkage(squareform(D, checks=False), "average"), tolerance, "distance")
    return first_seen(labels)


def first_seen(labels: np.ndarray) -> np.ndarray:
    """``labels`` renumbered from 0 in the order each first appears."""
    order: dict[int, int] = {}
    return np.array([order.setdefault(int(v), len(order)) for v in labels], dtype=np.int64)


def find(F: np.ndarray, fps: float, still: np.ndarray | None = None, moving: np.ndarray | None = None,
         Z: np.ndarray | None = None, Y: np.ndarray | None = None, mirrored: np.ndarray | None = None) -> Activities:
    """A take's activities from its filtered feature rows ``F`` (frames x columns) at ``fps``; their poses in
    every feature column when ``F`` holds only the ``moving`` ones, the others at ``still`` (the take's first
    row), so takes that move other columns can be compared.  The windows are read in ``Z`` when given (the
    same rows on the take's principal components: far fewer columns, the same cuts).  Where ``Y`` is given
    (the rows periods are read in, ``mirrored`` beside them), a cut the motion comes back to itself across is
    no cut (:func:`_through`)."""
    s = step(fps)
    W = windows(F if Z is None else Z, fps)
    cuts = change_points(W, min_len=max(2, round(MIN_S * RATE_HZ)), max_len=round(MAX_S * RATE_HZ))
    rows = np.minimum(cuts * s, len(F) - 1)
    if Y is not None:
        rows = _through(rows, Y, mirrored, fps)
    edges = [0, *rows.tolist(), len(F)]
    poses = [F[a:b:s] for a, b in itertools.pairwise(edges)]
    kinds = cluster(poses)
    # a stretch cut only because it reached MAX_S is one activity with its neighbour when they are of one kind
    longest = round(MAX_S * RATE_HZ) * s
    forced = (np.diff(edges)[:-1] >= longest) | (np.diff(edges)[1:] >= longest)
    keep = np.flatnonzero((kinds[1:] != kinds[:-1]) | ~forced)
    merged_rows = rows[keep]
    merged_edges = [0, *merged_rows.tolist(), len(F)]
    merged = [_full(F[a:b:s], still, moving) for a, b in itertools.pairwise(merged_edges)]
    return Activities(merged_rows.astype(np.int64), first_seen(kinds[np.r_[0, keep + 1]]), tuple(merged))


def _through(rows: np.ndarray, Y: np.ndarray, mirrored: np.ndarray | None, fps: float) -> np.ndarray:
    """``rows`` (activity cuts) without those inside a bout: where the two activities either side come back
    to themselves together (:func:`core.periods.period`, within its ``RETURN``), neither does alone, each
    lasts one of their periods but not two, and the motion before the cut comes back after it as near
    (:func:`_across`).  A window of one second cannot hold the mean pose of a slow cycle (a twist to each
    side, 3-4 s), so the halves of a short bout of it read as two activities, each holding one cycle but
    not two; a bout that comes back alone keeps its ends, and so does a stretch that holds two periods and
    does not come back."""
    def period(lo: int, hi: int) -> periods.Period | None:
        return periods.period(Y[lo:hi], fps, None if mirrored is None else mirrored[lo:hi])

    kept: list[int] = []
    edges = [0, *rows.tolist(), len(Y)]
    alone: dict[tuple[int, int], periods.Period | None] = {}  # each activity is read as the left and the right

    def comes_back(lo: int, hi: int) -> bool:
        if (lo, hi) not in alone:
            alone[lo, hi] = period(lo, hi)
        return alone[lo, hi] is not None

    for i in range(1, len(edges) - 1):
        a, c, b = (kept[-1] if kept else 0), edges[i], edges[i + 1]
        if comes_back(a, c) or comes_back(c, b):
            kept.append(c)
            continue
        found = period(a, b)
        flip = None if mirrored is None else mirrored[a:b]
        if (found is None or not found.rows <= min(c - a, b - c) <= max(c - a, b - c) < 2 * found.rows
                or _across(Y[a:b], flip, c - a, found, fps) > periods.RETURN):  # fmt: skip
            kept.append(c)
    return np.array(kept, dtype=np.int64)


def _across(Y: np.ndarray, mirrored: np.ndarray | None, cut: int, found: periods.Period, fps: float) -> float:
    """How unlike the poses up to a lag before row ``cut`` of ``Y`` are those a lag later, past the cut (their
    mirrors when ``found.mirrored``), at the nearest lag within :data:`core.periods.DRIFT` of the period: the
    root-mean-square distance over that of two unrelated poses within a period of the cut, read at
    :data:`core.periods.RATE_HZ` as :func:`core.periods.period` reads its stretch."""
    step = max(1, round(fps / periods.RATE_HZ))
    period = round(found.rows)
    other = mirrored if (found.mirrored and mirrored is not None) else Y
    base = periods.unrelated(Y[max(0, cut - period) : cut + period])  # a period either side of the cut
    if base <= 0:
        return 0.0
    best = np.inf
    for lag in range(round(periods.DRIFT[0] * period), round(periods.DRIFT[1] * period) + 1, step):
        t = np.arange(max(0, cut - lag), min(cut, len(Y) - lag), step)  # each pair straddles the cut
        if t.size * 2 * step < lag:
            continue
        best = min(best, float(np.sqrt(np.mean(np.sum((other[t + lag] - Y[t]) ** 2, axis=1)))))
    return best / base


def _full(rows: np.ndarray, still: np.ndarray | None, moving: np.ndarray | None) -> np.ndarray:
    """``rows`` of the moving columns in every column, the others at ``still``."""
    if still is None or moving is None:
        return rows
    out = np.tile(np.asarray(still, dtype=float), (len(rows), 1))
    out[:, moving] = rows
    return out
