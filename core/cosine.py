"""Velocities and cosine distance (step 4 of the paper).

The distance ``1 - a.b / (|a||b|)`` has two forms: :func:`between` for two
vectors as Python floats (HCC's loop, one pair at a time) and
:func:`distance` for arrays of rows.  Both take the same operations in the
same order (the dot product and squared norms summed one dimension after
another from the first, then one square root, one product and one
division), so they agree bit for bit and a tie is a tie in either.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from operator import mul

import numpy as np

#: below this norm a vector has no direction; its distance to anything is 1
ZERO_NORM = 1e-12


def velocities(Z: np.ndarray) -> np.ndarray:
    """``v_i = z_{i+1} - z_i``: one row fewer than ``Z``."""
    return np.diff(Z, axis=0)


def norm(v: Sequence[float]) -> float:
    """``|v|`` of one vector, summed as :func:`distance` sums it."""
    return math.sqrt(sum(map(mul, v, v)))


def between(a: Sequence[float], na: float, b: Sequence[float], nb: float) -> float:
    """The cosine distance of two vectors whose norms ``na``, ``nb`` are known; 1 when either has no direction."""
    if na < ZERO_NORM or nb < ZERO_NORM:
        return 1.0
    return 1.0 - sum(map(mul, a, b)) / (na * nb)


def _rowwise_sum(P: np.ndarray) -> np.ndarray:
    """Sum each row of ``P`` one column after another, as ``sum()`` adds a list."""
    total = np.zeros(P.shape[0])
    for column in P.T:
        total = total + column
    return total


def norms(V: np.ndarray) -> np.ndarray:
    """:func:`norm` of every row of ``V``."""
    return np.sqrt(_rowwise_sum(V * V))


def distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """:func:`between` row by row, in [0, 2]; exactly 1 where either norm is ~0."""
    a = np.atleast_2d(np.asarray(a, dtype=np.float64))
    b = np.atleast_2d(np.asarray(b, dtype=np.float64))
    na, nb = norms(a), norms(b)
    with np.errstate(divide="ignore", invalid="ignore"):
        d = 1.0 - _rowwise_sum(a * b) / (na * nb)
    d[(na < ZERO_NORM) | (nb < ZERO_NORM)] = 1.0
    return d


def adjacent(V: np.ndarray) -> np.ndarray:
    """Cosine distance between each row of ``V`` and the next."""
    return distance(V[:-1], V[1:])
