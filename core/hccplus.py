"""HCC+: the paper's hierarchical cosine clustering, told where the trajectory bends and where the body rests.

The benchmark (bench/results.md) shows what paper-exact HCC misses:

- at rest the velocity is filtered noise pointing anywhere, so HCC cuts a
  hold into many small clusters (over-segmentation near rest);
- movements that turn by less than 90 degrees are merged into one, even
  where the turn is sharp or happens while the body slows down.

HCC+ keeps the clustering (smallest cosine distance first, least-squares
slopes, the paper's 90-degree rule) and adds two kinds of rows, found from
the reduced trajectory's speed and curvature:

- bends: curvature peaks at least ``bend`` x the take's median curvature, at
  least 0.2 s apart.  Curvature ``|v x a| / |v|^3`` peaks where the direction
  changes quickly, and where the body slows down between two movements;
- holds: runs slower than ``rest`` x the mean speed, and the take's own
  resting start and end.

First pass: HCC with a wall at every bend, so the clusters on each side grow
to whole movements before they are compared.  Inside a hold anything merges
(with the movements it touches) and its middle row is a wall, so each hold
between two movements is cut exactly once, and a resting start or end not at all.  Second pass:
the same clustering continues from those clusters; two clusters meeting at a
bend now merge unless they turn by more than ``turn`` (a cosine distance:
0.3 is about 45 degrees), and everywhere else by the paper's rule.
"""

from __future__ import annotations

import numpy as np
from scipy import signal

from . import hcc
from .baselines import curvature, runs, speed

REST = 0.12
BEND = 2.0
TURN = 0.3
BEND_GAP_S = 0.2
REST_GAP_S = 0.1


def bends(Z: np.ndarray, fps: float, bend: float = BEND) -> np.ndarray:
    """Rows where the trajectory bends: curvature peaks ``bend`` x above its median, 0.2 s apart."""
    kappa = curvature(Z)
    peaks, _ = signal.find_peaks(kappa, height=bend * np.median(kappa), distance=max(1, round(BEND_GAP_S * fps)))
    return peaks


def holds(Z: np.ndarray, fps: float, rest: float = REST) -> list[tuple[int, int]]:
    """Runs (first, last row) slower than ``rest`` x the mean speed; gaps under 0.1 s are closed."""
    s = speed(Z)
    slow = s < rest * s.mean()
    gap = round(REST_GAP_S * fps)
    for a, b in runs(~slow):  # close short gaps between slow runs
        if a > 0 and b < len(s) - 1 and b - a + 1 < gap:
            slow[a : b + 1] = True
    return runs(slow)


def boundaries(
    Z: np.ndarray, fps: float, *, rest: float = REST, bend: float = BEND, turn: float = TURN, threshold: float = 1.0
) -> np.ndarray:
    """HCC+ boundaries of a reduced trajectory ``Z`` (frames x k) sampled at ``fps``.

    ``threshold`` replaces the paper's rule (1.0, a right angle) away from bends and holds.
    """
    n = len(Z)
    if speed(Z).mean() <= 0:
        return np.empty(0, dtype=np.int64)
    at_bends = bends(Z, fps, bend)
    walls, second = np.full(n, threshold), np.full(n, threshold)
    walls[at_bends], second[at_bends] = -1.0, min(turn, threshold)
    for a, b in holds(Z, fps, rest):
        # a hold merges with whatever it touches (its edge rows included) ...
        walls[a : b + 2] = second[a : b + 2] = 2.0
        if a > 0 and b < n - 1:  # ... and, between two movements, is cut once in its middle
            walls[(a + b) // 2] = second[(a + b) // 2] = -1.0
    first_pass = hcc.clusters(Z, walls)
    return hcc.boundaries(Z, second, start=[a for a, _ in first_pass])
