"""A picture of one segmentation, in the frames and marker names the animator sees (matplotlib, dev only)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..core import Segmentation, baselines


def draw_take(seg: Segmentation, path: Path, title: str = "", prefix: str = "prim_") -> Path:
    """Three rows over the take's frames: the body's main movement directions, its speed, each cut's strength."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    Z = seg.trajectory
    frames = np.arange(seg.frames) + seg.first_frame
    cuts = seg.boundary_frames
    fig, (top, middle, bottom) = plt.subplots(3, 1, figsize=(12, 7), sharex=True, height_ratios=(3, 2, 2))
    shown = min(3, Z.shape[1])
    for i in range(shown):
        top.plot(frames, Z[:, i], lw=1.2, label=f"movement direction {i + 1}")
    speed = baselines.speed(Z) * seg.fps
    middle.plot(frames, speed, color="0.35", lw=1.0, label="speed of the whole body (feature units / s)")
    strength = ("strength of each cut (degrees): below 90 how sharply the motion turns at a slowing, "
                "90-180 a rest, by its length (180: the longest)"
                if seg.method == "hcc+" else "strength of each cut: how sharply the motion turns there (degrees)")
    bottom.bar(cuts, seg.strengths, width=max(1.0, seg.frames / 400), color="C3", label=strength)
    if seg.method in ("hcc", "hcc+"):
        bottom.axhline(seg.settings.angle, color="C3", lw=0.8, ls="--",
                       label=f"granularity: cuts weaker than {seg.settings.angle:g}° go")  # fmt: skip
    for ax in (top, middle, bottom):
        for c in cuts:
            ax.axvline(c, color="0.3", lw=0.6, alpha=0.5)
    for i, c in enumerate(cuts.tolist(), start=2):  # numbered as the segment each starts
        top.annotate(f"{prefix}{i:03d}", (c, 1.0), xycoords=("data", "axes fraction"), rotation=90,
                     fontsize=6, va="bottom", ha="center", color="0.25")  # fmt: skip
    top.set_ylabel("pose (principal\ncomponents)")
    top.legend(loc="lower right", fontsize=7, ncols=shown)
    top.set_title(
        f"{title}  {seg.method}: {seg.boundaries.size} cuts, {seg.boundaries.size + 1} primitives; "
        f"the pose is summarised by {seg.components} directions of movement "
        f"({seg.explained_variance:.0%} of its variation), {shown} drawn",
        fontsize=9,
        pad=28,
    )
    middle.set_ylabel("speed")
    middle.legend(loc="upper right", fontsize=7)
    bottom.set_ylim(0, 185)
    bottom.set_ylabel("cut strength (°)")
    bottom.set_xlabel(f"frame ({seg.fps:g} fps); grey lines are the markers")
    bottom.legend(loc="upper right", fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
