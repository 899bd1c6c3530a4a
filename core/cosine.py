"""Velocities and cosine distance (step 4 of the paper)."""

from __future__ import annotations

import numpy as np

#: below this norm a vector has no direction; its distance to anything is 1
ZERO_NORM = 1e-12


def velocities(Z: np.ndarray) -> np.ndarray:
    """``v_i = z_{i+1} - z_i``: one row fewer than ``Z``."""
    return np.diff(Z, axis=0)


def distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``1 - a.b / (|a||b|)`` row by row, in [0, 2]; exactly 1 where either norm is ~0."""
    a = np.atleast_2d(a)
    b = np.atleast_2d(b)
    return distance_with_norms(a, _norms(a), b, _norms(b))


def _norms(V: np.ndarray) -> np.ndarray:
    return np.sqrt(np.einsum("ij,ij->i", V, V))


def distance_with_norms(a: np.ndarray, na: np.ndarray, b: np.ndarray, nb: np.ndarray) -> np.ndarray:
    """:func:`distance` for rows whose norms ``na``, ``nb`` are already known."""
    d = 1.0 - np.einsum("ij,ij->i", a, b) / np.maximum(na * nb, 1e-300)
    d[np.minimum(na, nb) < ZERO_NORM] = 1.0
    return d


def adjacent(V: np.ndarray) -> np.ndarray:
    """Cosine distance between each row of ``V`` and the next."""
    return distance(V[:-1], V[1:])
