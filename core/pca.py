"""Principal components up to a share of variance (step 3 of the paper)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Reduction:
    """The reduced trajectory and what it kept."""

    Z: np.ndarray
    components: int
    explained: float
    #: the components kept (components x dims): ``Z`` is the centred rows times its transpose
    axes: np.ndarray | None = None


def reduce(X: np.ndarray, variance: float = 0.8) -> Reduction:
    """Project centred rows onto the fewest components explaining >= ``variance``.

    The components come from the SVD of the centred scatter matrix
    (dims x dims), which gives the same components and variances as the SVD
    of the centred rows at a fraction of the cost for tall takes.  Constant
    input has no variance to explain; it keeps one (zero) component so later
    stages see a flat line.
    """
    if not 0 < variance <= 1:
        raise ValueError(f"variance share must lie in (0, 1], got {variance}")
    centred = X - X.mean(axis=0)
    _, power, Vt = np.linalg.svd(centred.T @ centred, hermitian=True)
    total = power.sum()
    if total <= 1e-300:
        return Reduction(np.zeros((X.shape[0], 1)), 1, 1.0, np.zeros((1, X.shape[1])))
    k, share = kept(power, variance)
    # as components x frames (BLAS's fastest layout for this product), then rows made contiguous for HCC
    return Reduction(np.ascontiguousarray((Vt[:k] @ centred.T).T), k, share, Vt[:k])


def kept(power: np.ndarray, variance: float) -> tuple[int, float]:
    """How many of the components with these variances (largest first) reach ``variance``, and the share
    they explain."""
    share = np.cumsum(power) / max(float(power.sum()), 1e-300)
    # the tolerance keeps exact shares (e.g. 0.8 of two equal components) from
    # being missed through rounding
    k = min(int(np.searchsorted(share, variance - 1e-12) + 1), len(power))
    return k, float(share[k - 1])
