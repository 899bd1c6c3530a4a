"""The paper's HCC pseudo-code transcribed literally: the oracle for :mod:`core.hcc`.

Each pass recomputes the distance of every adjacent pair of clusters,
takes the argmin (lowest position on ties), merges while it is <= 1, and
refits the merged cluster's slope from its rows.  O(n^2 k): only for tests
and for measuring the fast version against.
"""

from __future__ import annotations

import numpy as np

from ..core.checks import as_trajectory
from ..core.cosine import distance


def slope(Z: np.ndarray, first: int, last: int) -> np.ndarray:
    """Least-squares slope of rows ``first..last`` against the row index."""
    block = Z[first : last + 1]
    t = np.arange(first, last + 1, dtype=np.float64)
    t -= t.mean()  # centred time sums to zero, so the rows need no centring
    return t @ block / (t @ t)


def boundaries(Z: np.ndarray, threshold: float | np.ndarray = 1.0, start: np.ndarray | None = None) -> np.ndarray:
    """Same contract as :func:`core.hcc.boundaries`."""
    Z = as_trajectory(Z, name="Z")
    threshold = np.asarray(threshold, dtype=np.float64)
    per_row = np.ndim(threshold) > 0
    firsts = list(range(len(Z) - 1)) if start is None else sorted(set(int(s) for s in start))
    spans = [[a, b] for a, b in zip(firsts, [*firsts[1:], len(Z) - 1])]  # rows covered by each cluster
    vectors = [slope(Z, a, b) for a, b in spans]
    while len(spans) > 1:
        V = np.array(vectors)
        cd = distance(V[:-1], V[1:])
        limit = threshold[[b for _, b in spans[:-1]]] if per_row else threshold  # at the row where pairs meet
        cd[cd > limit] = np.inf  # pairs that may not merge
        i = int(np.argmin(cd))
        if not np.isfinite(cd[i]):
            break
        spans[i][1] = spans[i + 1][1]
        del spans[i + 1], vectors[i + 1]
        vectors[i] = slope(Z, *spans[i])
    return np.array([b for _, b in spans[:-1]], dtype=np.int64)


def hccplus_boundaries(Z: np.ndarray, fps: float, threshold: float) -> np.ndarray:
    """HCC+ (``core.hccplus``) at one threshold, as the literal HCC above run from its cues.

    The rests, stops and dips are ``core.hccplus``'s own; what this checks is
    that its levels, computed once, give at every threshold what clustering
    from those starting primitives with that threshold gives, and that from
    90 degrees on (a threshold of 1) only the rests stronger than it are left.
    """
    from ..core import hccplus

    found = hccplus.cues(Z, fps)
    if threshold >= 1.0:
        return found.rests[hccplus.rest_levels(found.rest_rows) > threshold]
    walls = found.walls
    cuts = np.union1d(walls, found.dips)
    if cuts.size == 0:
        return cuts.astype(np.int64)
    limit = np.full(len(Z), float(threshold))
    limit[walls] = -1.0  # a rest or a stop is never merged
    return boundaries(Z, limit, start=[0, *cuts.tolist()])
