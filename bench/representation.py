"""Which feature representation should be the default?  Measured on the bundled CMU takes.

    .venvs/dev/bin/python bench/representation.py

Per take and representation: frame-to-frame jumps larger than 0.5 in any
feature column (encoding discontinuities: Euler wraps and flips), principal
components kept, boundaries per second, and HCC's stability (F1 at 1/6 s)
against resampling to 60 fps and against small noise on the joint angles.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import speed
import synthetic
from scipy import signal

from mocapseg import core
from mocapseg.core import features
from mocapseg.dev import bvh, evaluate

HERE = Path(__file__).resolve().parent


def seconds(X: np.ndarray, fps: float) -> np.ndarray:
    return core.segment(X, fps).boundaries / fps


def main() -> None:
    rng = np.random.default_rng(0)
    rows, totals = [], {r: [] for r in features.REPRESENTATIONS}
    for path in sorted((HERE.parent / "tests" / "data").glob("*.bvh")):
        take = bvh.read(path)
        bones = take.bones()
        if path.stem in synthetic.REFERENCE_POSE_TAKES:
            bones = [(a[1:], order) for a, order in bones]
        noisy_bones = [(a + rng.normal(scale=np.radians(0.3), size=a.shape), order) for a, order in bones]
        cells = [path.stem]
        for rep in features.REPRESENTATIONS:
            X = features.stack(bones, rep)
            seg = core.segment(X, take.fps)
            base = seg.boundaries / take.fps
            half = seconds(signal.resample_poly(X, 1, 2, axis=0, padtype="line"), take.fps / 2)
            noisy = seconds(features.stack(noisy_bones, rep), take.fps)
            f_half = evaluate.match(half, base, 1 / 6).f1
            f_noise = evaluate.match(noisy, base, 1 / 6).f1
            jumps = features.jump_count(X, 0.5)
            totals[rep].append((jumps, f_half, f_noise))
            cells += [
                jumps,
                seg.components,
                f"{len(base) / (len(X) / take.fps):.2f}",
                f"{f_half:.2f}",
                f"{f_noise:.2f}",
            ]
        rows.append(cells)
    mean = ["mean"]
    for rep in features.REPRESENTATIONS:
        j, h, n = zip(*totals[rep], strict=True)
        mean += [f"{np.mean(j):.1f}", "", "", f"{np.mean(h):.3f}", f"{np.mean(n):.3f}"]
    rows.append(mean)
    header = ["take"] + [
        f"{rep[:4]} {c}" for rep in features.REPRESENTATIONS for c in ("jumps", "k", "bnd/s", "F1 60fps", "F1 noise")
    ]
    print(speed.table(header, rows))


if __name__ == "__main__":
    main()
