"""The whole pipeline: filter, reduce, segment (steps 2-5 of the paper)."""

from __future__ import annotations

import itertools
import time
from dataclasses import dataclass, field

import numpy as np

from . import baselines, hcc, hccplus
from .checks import as_trajectory, check_fps
from .lowpass import lowpass
from .pca import reduce

#: every accepted ``method`` name
METHODS: tuple[str, ...] = ("hcc", "hcc+", "velocity", "curvature")


@dataclass(frozen=True)
class Segmentation:
    """Boundaries of one take and what it took to find them."""

    boundaries: np.ndarray
    frames: int
    fps: float
    method: str
    components: int
    explained_variance: float
    timings: dict[str, float] = field(default_factory=dict)
    trajectory: np.ndarray | None = field(default=None, repr=False)
    #: the frame number of row 0, so callers can speak in their own frames
    first_frame: int = 0

    @property
    def boundary_frames(self) -> np.ndarray:
        """Boundaries as frame numbers (``first_frame`` + row)."""
        return self.boundaries + self.first_frame

    @property
    def segments(self) -> list[tuple[int, int]]:
        """``(start, end)`` row pairs covering every row; neighbours share their boundary row."""
        edges = [0, *self.boundaries.tolist(), self.frames - 1]
        return list(itertools.pairwise(edges))


def _run_method(Z: np.ndarray, fps: float, method: str) -> np.ndarray:
    if method == "hcc":
        return hcc.boundaries(Z)
    if method == "hcc+":
        return hccplus.boundaries(Z, fps)
    if method == "velocity":
        return baselines.velocity_boundaries(Z)
    if method == "curvature":
        return baselines.curvature_boundaries(Z, fps)
    raise ValueError(f"unknown method {method!r}; expected one of {', '.join(METHODS)}")


def segment(
    features: np.ndarray,
    fps: float,
    *,
    cutoff_hz: float = 3.0,
    filter_order: int = 5,
    variance: float = 0.8,
    method: str = "hcc",
) -> Segmentation:
    """Segment a take given as feature rows (frames x dims) sampled at ``fps``.

    ``cutoff_hz`` and ``filter_order`` set the zero-phase Butterworth
    low-pass, ``variance`` the share of variance the kept principal
    components must reach, ``method`` the rule that turns the reduced
    trajectory into boundaries (one of :data:`METHODS`).
    """
    start = time.perf_counter()
    X = as_trajectory(features)
    fps = check_fps(fps)
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; expected one of {', '.join(METHODS)}")
    t0 = time.perf_counter()
    # channels that never change carry no motion (CMU files hold many): they
    # would filter to themselves and add no variance, so they are left out
    moving = np.flatnonzero((X != X[0]).any(axis=0))
    filtered = lowpass(X[:, moving] if moving.size else X[:, :1], fps, cutoff_hz, filter_order)
    t1 = time.perf_counter()
    reduction = reduce(filtered, variance)
    t2 = time.perf_counter()
    bounds = _run_method(reduction.Z, fps, method)
    t3 = time.perf_counter()
    timings = {"lowpass": t1 - t0, "pca": t2 - t1, method: t3 - t2, "total": t3 - start}
    return Segmentation(
        boundaries=np.asarray(bounds, dtype=np.int64),
        frames=X.shape[0],
        fps=fps,
        method=method,
        components=reduction.components,
        explained_variance=reduction.explained,
        timings=timings,
        trajectory=reduction.Z,
    )
