"""Walls: rows HCC never merges across, which split a take into independent parts.

Two neighbouring clusters further apart than their threshold are not merged,
and nothing else reads their distance.  So if the clusters on either side of
a row never come within the threshold, however each of them grows, the two
sides evolve independently and HCC makes the same merges with merging at that
row forbidden.  :mod:`.hcc_batches` then lets each part between such rows
commit up to its own first undercut instead of the take's, which takes far
fewer batches where a take turns back on itself between two frames (Euler
features do at their wraps and flips).

Which rows qualify is known only at the end.  A run forbids merging at every
row whose two first clusters are already apart (a tentative wall), records
every cluster each side of such a row passes through, and checks afterwards
that every pairing of them stayed apart, with a margin for rounding.  When one
did not, :mod:`.hcc` runs the stretch between the neighbouring walls that held
again, and checks those walls once more.
"""

from __future__ import annotations

import numpy as np

from .cosine import ZERO_NORM, adjacent
from .hcc_batches import NEVER, partition_sums

#: a checked distance must exceed the threshold by this much, so that rounding cannot hide a merge
MARGIN = 1e-9
#: walls pay where the parts are long; a cusp every few rows (noise) would mostly fail the check
MIN_PART = 100


def tentative(Z: np.ndarray, limit: np.ndarray, starts: np.ndarray, min_part: float = MIN_PART) -> np.ndarray:
    """Cluster boundaries whose first two clusters are apart: rows that may turn out to be walls.

    Rows whose threshold can never be met are walls already and are left
    out, as are all rows when there are more than one per ``min_part`` rows.
    """
    rows = starts[1:]
    if rows.size == 0:
        return rows
    gaps = adjacent(partition_sums(Z, starts)[2])
    at = limit[rows]
    found = rows[(at >= NEVER) & (gaps > at + MARGIN)]
    return found if found.size * min_part <= len(Z) else found[:0]


class Watch:
    """The clusters on either side of each tentative wall, recorded as a run grows them.

    Left of row ``f`` a cluster covers rows ``s..f``; it is recorded by ``s``.
    Right of it a cluster covers rows ``f..e+1``; it is recorded by ``e``, its
    last velocity.  The heap loop appends to :attr:`left` and :attr:`right`
    directly; the batches call :meth:`merged`.  :func:`failed` checks the records.
    """

    def __init__(self, m: int, starts: np.ndarray, rows: np.ndarray) -> None:
        self.at = np.zeros(m + 2, bool)
        self.at[rows] = True
        i = np.searchsorted(starts, rows)
        stops = np.append(starts[1:], m)
        self._left = [np.stack([rows, starts[i - 1]])]  # (row, first velocity) pairs
        self._right = [np.stack([rows, stops[i] - 1])]
        self.left: list[tuple[int, int]] = []  # (row, first velocity), from the heap loop
        self.right: list[tuple[int, int]] = []  # (row, last velocity)

    def merged(self, firsts: np.ndarray, lasts: np.ndarray) -> None:
        """New clusters ``firsts[i]..lasts[i]``: note those that border a tentative wall."""
        grew = self.at[np.concatenate([lasts + 1, firsts])]
        if not np.count_nonzero(grew):  # the common case: neither side of any wall grew
            return
        left, right = grew[: firsts.size], grew[firsts.size :]
        self._left.append(np.stack([lasts[left] + 1, firsts[left]]))
        self._right.append(np.stack([firsts[right], lasts[right]]))

    def records(self) -> tuple[np.ndarray, np.ndarray]:
        """Every (row, first velocity) left of a wall and (row, last velocity) right of one (2 x n each)."""
        left = np.concatenate([*self._left, np.array(self.left, np.int64).reshape(-1, 2).T], axis=1)
        right = np.concatenate([*self._right, np.array(self.right, np.int64).reshape(-1, 2).T], axis=1)
        return left, right


def failed(Z: np.ndarray, limit: np.ndarray, rows: np.ndarray, left: np.ndarray, right: np.ndarray) -> np.ndarray:
    """The ``rows`` where some recorded pair of clusters came within ``limit`` + :data:`MARGIN`.

    ``left`` and ``right`` hold records like :meth:`Watch.records`, in any
    order; records at rows not in ``rows`` are ignored.
    """
    if not rows.size:
        return rows
    left, right = _at(left, rows), _at(right, rows)
    # rows s..f left of the wall f, rows f..e+1 right of it (both sorted by wall)
    ls, ns = _slopes(Z, left[0], left[1], left[0])
    rs, nr = _slopes(Z, right[0], right[0], right[1] + 1)
    # every left cluster of a wall against every right one of the same wall
    count = np.bincount(np.searchsorted(rows, right[0]), minlength=rows.size)
    wall = np.searchsorted(rows, left[0])
    first = np.cumsum(count) - count
    i = np.repeat(np.arange(left.shape[1]), count[wall])
    j = np.arange(i.size) - np.repeat(np.cumsum(count[wall]) - count[wall], count[wall]) + first[wall[i]]
    cos = np.einsum("ij,ij->i", ls[i], rs[j]) / np.maximum(ns[i] * nr[j], 1e-300)
    # near no direction the engine's distance may be exactly 1 or not: do not rely on it
    close = (1.0 - cos <= limit[left[0, i]] + MARGIN) | (np.minimum(ns[i], nr[j]) < 2 * ZERO_NORM)
    return np.unique(left[0, i[close]])


def _at(records: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """The records at ``rows`` (sorted), ordered by row."""
    records = records[:, np.argsort(records[0], kind="stable")]
    i = np.minimum(np.searchsorted(rows, records[0]), rows.size - 1)
    return records[:, rows[i] == records[0]]


def _slopes(Z: np.ndarray, origin: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares slopes of the rows ``lo[i]..hi[i]``, and their norms.

    Time counts from each range's middle and rows from ``Z[origin[i]]`` (the
    wall), so the sums stay near the data's own magnitude.
    """
    n = hi - lo + 1
    offset = np.cumsum(n) - n
    row = np.arange(n.sum()) - np.repeat(offset - lo, n)
    t = row - np.repeat((lo + hi) / 2.0, n)  # time from each range's middle
    W = Z[row] - Z[np.repeat(origin, n)]
    slopes = np.add.reduceat(t[:, None] * W, offset, axis=0) * (12.0 / ((n - 1.0) * n * (n + 1.0)))[:, None]
    return slopes, np.sqrt(np.einsum("ij,ij->i", slopes, slopes))
