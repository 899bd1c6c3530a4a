"""A picture of one segmentation: the trajectory, the direction changes and the cuts (matplotlib, dev only)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..core import Segmentation, cosine, hcc


def segment_distances(Z: np.ndarray, segments: list[tuple[int, int]]) -> np.ndarray:
    """Cosine distance between the least-squares directions of neighbouring segments."""
    slopes = hcc.slopes(Z, [segments[0][0], *(b for _, b in segments)])
    return cosine.adjacent(slopes) if len(slopes) > 1 else np.empty(0)


def draw_take(seg: Segmentation, path: Path, title: str = "") -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    Z = seg.trajectory
    t = np.arange(seg.frames) / seg.fps
    cuts = seg.boundaries / seg.fps
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(11, 5.5), sharex=True, height_ratios=(3, 2))
    for i in range(min(3, Z.shape[1])):
        top.plot(t, Z[:, i], lw=1.2, label=f"PC {i + 1}")
    for c in cuts:
        top.axvline(c, color="0.3", lw=0.7, alpha=0.6)
        bottom.axvline(c, color="0.3", lw=0.7, alpha=0.6)
    top.set_ylabel("principal components")
    top.legend(loc="upper right", fontsize=8, ncols=3)
    top.set_title(
        f"{title}  {seg.method}: {seg.boundaries.size} boundaries, "
        f"{seg.components} components ({seg.explained_variance:.0%} variance)",
        fontsize=10,
    )
    step = cosine.adjacent(cosine.velocities(Z))
    bottom.plot(t[1:-1], step, color="0.7", lw=0.8, label="adjacent velocities")
    between = segment_distances(Z, seg.segments)
    if between.size:
        bottom.plot(cuts, between, "o", color="C3", ms=4, label="adjacent primitives")
    bottom.axhline(1.0, color="C3", lw=0.8, ls="--")
    bottom.set_ylim(-0.05, 2.05)
    bottom.set_ylabel("cosine distance")
    bottom.set_xlabel("seconds")
    bottom.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
