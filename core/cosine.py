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
    na = np.linalg.norm(a, axis=1)
    nb = np.linalg.norm(b, axis=1)
    ok = (na >= ZERO_NORM) & (nb >= ZERO_NORM)
    dots = np.einsum("ij,ij->i", a, b)
    d = np.ones(len(dots))
    d[ok] = 1.0 - dots[ok] / (na[ok] * nb[ok])
    return d


def adjacent(V: np.ndarray) -> np.ndarray:
    """Cosine distance between each row of ``V`` and the next."""
    return distance(V[:-1], V[1:])
