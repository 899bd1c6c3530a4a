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


def hccplus_boundaries(
    Z: np.ndarray, fps: float, *, rest: float = 0.12, bend: float = 2.0, turn: float = 0.3, threshold: float = 1.0
) -> np.ndarray:
    """HCC+'s rules (``core.hccplus``) written out pass by pass over the literal HCC above.

    The bends and holds are ``core.hccplus``'s own; what this checks is the
    clustering around them.
    """
    from ..core import hccplus

    n = len(Z)
    if np.linalg.norm(np.gradient(Z, axis=0), axis=1).mean() <= 0:
        return np.empty(0, dtype=np.int64)
    first, second = np.full(n, threshold), np.full(n, threshold)
    for row in hccplus.bends(Z, fps, bend).tolist():
        first[row] = -1.0  # a wall in the first pass
        second[row] = min(turn, threshold)  # the turn rule in the second
    for a, b in hccplus.holds(Z, fps, rest):
        first[a : b + 2] = second[a : b + 2] = 2.0  # a hold merges with whatever it touches
        if a > 0 and b < n - 1:
            first[(a + b) // 2] = second[(a + b) // 2] = -1.0  # and is cut once in its middle
    walls = boundaries(Z, first)
    return boundaries(Z, second, start=[0, *walls.tolist()])
