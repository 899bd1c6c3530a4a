"""Input validation shared by every stage, so bad input fails early and clearly."""

from __future__ import annotations

import numpy as np

MIN_FRAMES = 3


def as_trajectory(features: object, *, name: str = "features") -> np.ndarray:
    """Return ``features`` as a float64 (frames x dims) array or raise ``ValueError``.

    Rejects anything that is not 2-D, holds NaN or inf, or has fewer than
    three rows (two velocities are the least HCC can compare).
    """
    try:
        X = np.asarray(features, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a numeric array: {exc}") from None
    if X.ndim != 2:
        raise ValueError(f"{name} must be 2-D (frames x dims), got shape {X.shape}")
    if X.shape[1] == 0:
        raise ValueError(f"{name} has no columns (shape {X.shape})")
    if X.shape[0] < MIN_FRAMES:
        raise ValueError(f"{name} needs at least {MIN_FRAMES} frames, got {X.shape[0]}")
    # a finite sum proves there is no NaN or inf (one anywhere makes the sum non-finite);
    # a sum that merely overflows falls through to the element-wise check
    with np.errstate(over="ignore", invalid="ignore"):
        if np.isfinite(np.add.reduce(X, axis=None)):
            return X
    bad = ~np.isfinite(X)
    if bad.any():
        row, col = np.argwhere(bad)[0]
        raise ValueError(f"{name} holds {int(bad.sum())} NaN or infinite values (first at frame {row}, column {col})")
    return X


def check_fps(fps: float) -> float:
    """Return ``fps`` as a float or raise ``ValueError`` unless it is finite and positive."""
    fps = float(fps)
    if not np.isfinite(fps) or fps <= 0:
        raise ValueError(f"fps must be a positive number, got {fps}")
    return fps
