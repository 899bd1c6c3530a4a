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

    The takes' trajectories (each filtered and about its own mean pose, as its segmentation made it) are put
    in one principal-component space fitted to all of them, so their paths are comparable; the takes must
    share their feature columns (one skeleton, one representation).  The number of kinds is chosen by the
    tolerance (:data:`core.kinds.TOLERANCE`); the result does not depend on the order of the takes."""
    if not takes:
        return []
    for i, (X, seg) in enumerate(takes):
        X = as_trajectory(X, name=f"features of take {i}")
        if X.shape != (seg.frames, seg.basis.shape[1]):
            raise ValueError(
                f"take {i}: features of shape {X.shape} for a segmentation of {seg.frames} frames x "
                f"{seg.basis.shape[1]} columns: give each take's segmentation with the features it was made from"
            )
    spaces = kinds.shared_space([(seg.trajectory, seg.basis) for _, seg in takes], takes[0][1].settings.variance)
    paths = [kinds.paths(Y, seg.segments) for Y, (_, seg) in zip(spaces, takes, strict=True)]
    found = kinds.cluster(np.vstack(paths), tolerance)
    return np.split(found, np.cumsum([len(p) for p in paths])[:-1])
