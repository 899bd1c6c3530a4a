"""HCC+: the paper's hierarchical cosine clustering, told where the body slows down, bends or rests.

The benchmark (bench/results.md) shows what paper-exact HCC misses:

- at rest the velocity is filtered noise pointing anywhere, so HCC cuts a
  hold into many small clusters (over-segmentation near rest);
- movements that turn by less than 90 degrees, at a speed minimum or at a
  bend of the trajectory, are merged into one.

HCC+ keeps the clustering (smallest cosine distance first, least-squares
slopes, stop at 90 degrees) and adds candidate rows from the speed:

- slow-downs: local speed minima at most ``dip`` x the lower of the nearby
  speed peaks; bends: local curvature maxima ``bend`` x above the median;
- holds: runs slower than ``rest`` x the mean speed.  Inside a hold anything
  merges, so it becomes one cluster, cut once in its middle.

First pass: HCC with every candidate row as a wall, so the clusters on each
side grow to the size of whole movements before they are compared.  Second
pass: the same greedy merging over those clusters, where two clusters meeting
at a candidate row merge only if they turn by less than ``turn`` (cosine
distance), and elsewhere by the paper's rule.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage, signal

from . import hcc
from .baselines import curvature, speed

REST = 0.1
DIP = 0.4
BEND = 2.0
TURN = 0.3
PEAK_WINDOW_S = 0.4
REST_GAP_S = 0.1


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    edges = np.flatnonzero(np.diff(np.concatenate(([0], mask.astype(np.int8), [0]))))
    return list(zip(edges[::2], edges[1::2] - 1, strict=True))


def candidates(
    Z: np.ndarray, fps: float, *, rest: float = REST, dip: float = DIP, bend: float = BEND
) -> tuple[np.ndarray, np.ndarray, list[tuple[int, int]]]:
    """Rows where the body slows down, rows where it bends, and the holds (first, last row)."""
    n = len(Z)
    s = speed(Z)
    w = max(1, round(PEAK_WINDOW_S * fps))
    before = ndimage.maximum_filter1d(s, size=w + 1, origin=w // 2)
    after = ndimage.maximum_filter1d(s, size=w + 1, origin=-(w // 2))
    slow = signal.argrelmin(s)[0]
    slow = slow[s[slow] <= dip * np.minimum(before, after)[slow]]
    kappa = curvature(Z)
    bends = signal.argrelmax(kappa)[0]
    bends = bends[kappa[bends] >= bend * np.median(kappa)]
    resting = ndimage.binary_closing(s < rest * s.mean(), structure=np.ones(max(1, round(REST_GAP_S * fps))))
    holds = [(a, b) for a, b in _runs(resting) if a > 0 and b < n - 1]
    return slow, bends, holds


def boundaries(
    Z: np.ndarray,
    fps: float,
    *,
    rest: float = REST,
    dip: float = DIP,
    bend: float = BEND,
    turn: float = TURN,
) -> np.ndarray:
    """HCC+ boundaries of a reduced trajectory ``Z`` (frames x k) sampled at ``fps``."""
    n = len(Z)
    if speed(Z).mean() <= 0:
        return np.empty(0, dtype=np.int64)
    slow, bends, holds = candidates(Z, fps, rest=rest, dip=dip, bend=bend)
    walls = np.ones(n)
    walls[slow] = walls[bends] = -1.0
    second = np.ones(n)
    second[slow] = second[bends] = turn
    for a, b in holds:
        walls[a : b + 1] = second[a : b + 1] = 2.0
        walls[(a + b) // 2] = second[(a + b) // 2] = -1.0
    first_pass = hcc.clusters(Z, walls)
    return hcc.boundaries(Z, second, start=[a for a, _ in first_pass])
