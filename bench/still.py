"""How fast real takes move against takes that hold still: the evidence for ``core.pipeline.STILL_SPEED`` and
``core.hccplus.REST_FLOOR``.

    .venvs/dev/bin/python bench/still.py

For each bundled take (tests/data) and each labelled recording (bench/data;
also its markers' positions, the bench's second feature set, in metres),
and for motionless takes with per-channel jitter, the reduced trajectory's
speed in feature units per second (filtered and reduced as ``core.segment``
does): its peak, its 90th percentile, and HCC+'s rest threshold (``REST`` x
that percentile), with the boundaries every method finds in the noise takes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from labels import FPS, load, position_features, rotation_features

from mocapseg import core
from mocapseg.core import baselines, features, hccplus
from mocapseg.dev import bvh

ROOT = Path(__file__).resolve().parents[1]
RATES = (24.0, 30.0, 60.0, 120.0)
JITTER = (1e-7, 1e-4, 1e-3, 3e-3)
#: channels of the noise takes: 40 quaternion bones
CHANNELS = 160


def speeds(X: np.ndarray, fps: float) -> tuple[float, float]:
    """Peak and 90th-percentile speed (units per second) of the take's reduced trajectory."""
    s = baselines.speed(core.segment(X, fps).trajectory) * fps
    return float(s.max()), float(np.percentile(s, hccplus.MOVING_PERCENTILE))


def main() -> None:
    print(f"still below a peak of {core.pipeline.STILL_SPEED}/s; rests never faster than {hccplus.REST_FLOOR}/s\n")
    print("| take | fps | peak /s | 90th pct /s | rest threshold /s |")
    print("|---|---:|---:|---:|---:|")
    takes = [(p.stem, features.stack(t.bones()), t.fps) for p in sorted((ROOT / "tests" / "data").glob("*.bvh"))
             for t in [bvh.read(p)]]  # fmt: skip
    recordings = load()
    takes += [(r.name, rotation_features(r.markers), FPS) for r in recordings]
    takes += [(f"{r.name} (positions, m)", position_features(r.markers), FPS) for r in recordings]
    for name, X, fps in takes:
        peak, moving = speeds(X, fps)
        print(f"| {name} | {fps:.0f} | {peak:.2f} | {moving:.2f} | {hccplus.REST * moving:.3f} |")
    print("\n| jitter (rad) | fps | peak /s | boundaries (" + ", ".join(core.METHODS) + ") |")
    print("|---:|---:|---:|---|")
    rng = np.random.default_rng(0)
    pose = np.tile([1.0, 0.0, 0.0, 0.0], (1, CHANNELS // 4))
    for jitter in JITTER:
        for fps in RATES:
            X = np.repeat(pose, int(20 * fps), axis=0) + rng.normal(0.0, jitter, (int(20 * fps), CHANNELS))
            peak, _ = speeds(X, fps)
            found = [core.segment(X, fps, method=m).boundaries.size for m in core.METHODS]
            print(f"| {jitter:g} | {fps:.0f} | {peak:.3f} | {', '.join(map(str, found))} |")


if __name__ == "__main__":
    main()
