"""Kinds across takes: one set of kinds for the primitives of many takes (a library)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from . import kinds
from .checks import as_trajectory
from .pipeline import Segmentation


def group(takes: Sequence[tuple[np.ndarray, Segmentation]], tolerance: float | None = None) -> list[np.ndarray]:
    """One array of kinds per take, for the segments of each ``(features, segmentation)``, consistent across
    all of them: the same reach in two takes gets the same kind.

    The takes' details (each filtered and about its own mean pose, as its segmentation made it, on nearly
    every component: :data:`core.pca.DETAIL_VARIANCE`) are put in one principal-component space fitted to
    all of them at the takes' variance share, so their paths are comparable; the takes must
    share their feature columns (one skeleton, one representation).  The number of kinds is chosen by the
    tolerance (:data:`core.kinds.LIBRARY_TOLERANCE`); the result does not depend on the order of the takes."""
    if not takes:
        return []
    for i, (X, seg) in enumerate(takes):
        X = as_trajectory(X, name=f"features of take {i}")
        if X.shape != (seg.frames, seg.basis.shape[1]):
            raise ValueError(
                f"take {i}: features of shape {X.shape} for a segmentation of {seg.frames} frames x "
                f"{seg.basis.shape[1]} columns: give each take's segmentation with the features it was made from"
            )
    parts = [(seg.detail.T @ seg.detail, seg.basis, kinds.paths(seg.detail, seg.segments)) for _, seg in takes]
    return group_paths(parts, takes[0][1].settings.variance, tolerance)


def group_paths(parts: Sequence[tuple[np.ndarray, np.ndarray, np.ndarray]], variance: float,
                tolerance: float | None = None) -> list[np.ndarray]:  # fmt: skip
    """:func:`group` from what each take keeps of itself: its scatter (``Z.T @ Z``), its components and its
    segments' paths in its own space (:func:`core.kinds.paths`), so a batch can group takes it segmented
    one by one, elsewhere."""
    return group_shared(shared_paths(parts, variance), tolerance)


def shared_paths(parts: Sequence[tuple[np.ndarray, np.ndarray, np.ndarray]], variance: float) -> list[np.ndarray]:
    """Each take's segments' paths (``parts`` as :func:`group_paths` takes them) in one space fitted to all."""
    axes = kinds.shared_axes([(inner, basis) for inner, basis, _ in parts], variance)
    return [kinds.in_axes(np.asarray(P, dtype=float), basis, axes) for _, basis, P in parts]


def group_shared(shared: Sequence[np.ndarray], tolerance: float | None = None) -> list[np.ndarray]:
    """One array of kinds per take, from its paths in one shared space (:func:`shared_paths`)."""
    found = kinds.cluster(np.vstack(shared), kinds.LIBRARY_TOLERANCE if tolerance is None else tolerance)
    return np.split(found, np.cumsum([len(p) for p in shared])[:-1])
