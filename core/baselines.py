"""The paper's two baselines: velocity threshold and curvature maxima.

Both work on the same reduced trajectory as HCC, so a comparison measures
the segmentation rule and nothing else.  Speed and curvature are taken at
rows with central differences, so a boundary is a row index like HCC's.
"""

from __future__ import annotations

import numpy as np
from scipy import signal

#: a row is "slow" below this share of the take's mean speed
SPEED_FRACTION = 0.3
#: a curvature peak counts when it stands this many times above the take's median curvature
CURVATURE_FACTOR = 4.0
#: two curvature peaks closer than this (seconds) keep only the higher
CURVATURE_MIN_GAP_S = 0.1


def _interior(values: np.ndarray) -> np.ndarray:
    """Rows 1..n-2 of a per-row quantity, with 0-based row indices."""
    return np.arange(1, len(values) - 1)


def speed(Z: np.ndarray) -> np.ndarray:
    """Whole-body speed per row (central differences; ends one-sided)."""
    return np.linalg.norm(np.gradient(Z, axis=0), axis=1)


def curvature(Z: np.ndarray) -> np.ndarray:
    """``sqrt(|v|^2 |a|^2 - (v.a)^2) / |v|^3`` per row; 0 where the trajectory rests."""
    v = np.gradient(Z, axis=0)
    a = np.gradient(v, axis=0)
    vv = np.einsum("ij,ij->i", v, v)
    aa = np.einsum("ij,ij->i", a, a)
    va = np.einsum("ij,ij->i", v, a)
    num = np.sqrt(np.clip(vv * aa - va**2, 0.0, None))
    den = vv**1.5
    return np.divide(num, den, out=np.zeros_like(num), where=den > 1e-300)


def runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """The (first, last) index of every run of True in ``mask``."""
    edges = np.flatnonzero(np.diff(np.concatenate(([0], mask.astype(np.int8), [0]))))
    return list(zip(edges[::2].tolist(), (edges[1::2] - 1).tolist(), strict=True))


def velocity_boundaries(Z: np.ndarray, fraction: float = SPEED_FRACTION) -> np.ndarray:
    """One boundary per run of rows slower than ``fraction`` x mean speed: its slowest row.

    Runs touching the first or last row are the take's own start and end, not
    boundaries between primitives, and are skipped.
    """
    s = speed(Z)
    rows = _interior(s)
    slow = s[rows] < fraction * s.mean()
    out = []
    for first, last in runs(slow):
        if first == 0 or last == len(rows) - 1:
            continue
        out.append(rows[first + int(np.argmin(s[rows[first : last + 1]]))])
    return np.array(out, dtype=np.int64)


def curvature_boundaries(
    Z: np.ndarray,
    fps: float,
    factor: float = CURVATURE_FACTOR,
    min_gap_s: float = CURVATURE_MIN_GAP_S,
) -> np.ndarray:
    """Local maxima of curvature above ``factor`` x its median, at least ``min_gap_s`` apart."""
    kappa = curvature(Z)
    rows = _interior(kappa)
    inner = kappa[rows]
    height = factor * float(np.median(inner))
    if height <= 0:
        return np.empty(0, dtype=np.int64)
    peaks, _ = signal.find_peaks(inner, height=height, distance=max(1, round(min_gap_s * fps)))
    return rows[peaks].astype(np.int64)
