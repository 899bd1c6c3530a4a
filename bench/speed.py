"""Speed of the engine, printed as tables (median of several runs on this machine).

    python bench/speed.py            # the full tables, up to 10^6 rows
    python bench/speed.py --quick    # up to 10^5 rows

1. ``core.segment`` on a CMU-sized take (6250 frames x 93 Euler channels,
   real CMU motion from tests/data), HCC beside the naive transcription
   (``mocapseg.dev.oracle``) in the same run.  Target: <= 100 ms, >= 30x.
2. ``core.hcc.levels`` (the whole hierarchy) on smooth 8-D trajectories from
   10^3 to 10^6 rows, with its peak memory and the naive version where it
   finishes in reasonable time.  Target: <= 4 s at 10^5 rows.
3. ``core.group`` on 10,000 primitives: repeated-work takes of one skeleton
   (bench/repetitions.py), with its peak memory.  Target: <= 5 s, <= 1 GB.
"""

from __future__ import annotations

import argparse
import statistics
import time
import tracemalloc
from pathlib import Path

import numpy as np

from mocapseg import core
from mocapseg.core import features, hcc, lowpass
from mocapseg.dev import bvh, oracle

ROOT = Path(__file__).resolve().parents[1]

CMU_FRAMES = 6250


def cmu_take(representation: str = "euler") -> tuple[np.ndarray, float]:
    """6250 frames of real CMU motion on the 31-joint skeleton, takes joined end to end."""
    parts = []
    for name in ("01_01", "131_01", "131_02", "131_03", "12_01", "13_32"):
        take = bvh.read(ROOT / "tests" / "data" / f"{name}.bvh")
        parts.append(features.stack(take.bones(), representation))
    X = np.concatenate(parts)[:CMU_FRAMES]
    assert X.shape[0] == CMU_FRAMES
    return X, 120.0


def smooth_trajectory(n: int, k: int = 8, seed: int = 0) -> np.ndarray:
    """A random walk low-passed like real motion: smooth, with turns at every scale."""
    rng = np.random.default_rng(seed)
    return lowpass.lowpass(np.cumsum(rng.normal(size=(n, k)), axis=0), 120.0, 3.0, 5)


def median_time(repeats: int, fn, *args):
    """Median seconds of ``fn(*args)`` over ``repeats`` runs, and its last result."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = fn(*args)
        times.append(time.perf_counter() - t0)
    return statistics.median(times), result


def naive_segment(X: np.ndarray, fps: float) -> np.ndarray:
    """The same pipeline with the naive HCC."""
    moving = np.flatnonzero((X != X[0]).any(axis=0))
    Z = core.pca.reduce(lowpass.lowpass(X[:, moving], fps, 3.0, 5), 0.8).Z
    return oracle.boundaries(Z)


def table(header: list[str], rows: list[list[str]]) -> str:
    widths = [max(len(str(x)) for x in col) for col in zip(header, *rows, strict=True)]
    line = lambda cells: "| " + " | ".join(str(c).rjust(w) for c, w in zip(cells, widths, strict=True)) + " |"  # noqa: E731
    return "\n".join([line(header), "|" + "|".join("-" * (w + 2) for w in widths) + "|", *map(line, rows)])


def pipeline_table(repeats: int) -> str:
    rows = []
    for representation in ("euler", "quaternion"):
        X, fps = cmu_take(representation)
        runs = [core.segment(X, fps, method="hcc") for _ in range(repeats)]  # the paper's HCC, as the naive one
        seg = runs[-1]
        fast = statistics.median(r.timings["total"] for r in runs)
        stages = {k: statistics.median(r.timings[k] for r in runs) for k in ("lowpass", "pca", "hcc")}
        naive, naive_bounds = median_time(max(1, repeats // 3), naive_segment, X, fps)
        assert np.array_equal(naive_bounds, seg.boundaries)
        rows.append(
            [
                f"{X.shape[0]} x {X.shape[1]} ({representation})",
                seg.components,
                seg.boundaries.size,
                f"{stages['lowpass'] * 1e3:.1f}",
                f"{stages['pca'] * 1e3:.1f}",
                f"{stages['hcc'] * 1e3:.1f}",
                f"{fast * 1e3:.1f}",
                f"{naive * 1e3:.0f}",
                f"{naive / fast:.0f}x",
            ]
        )
    header = [
        "take",
        "k",
        "boundaries",
        "lowpass ms",
        "pca ms",
        "hcc ms",
        "segment ms",
        "naive ms",
        "speed-up",
    ]
    return table(header, rows)


def scaling_table(sizes: list[int], repeats: int) -> str:
    rows = []
    previous = None
    for n in sizes:
        Z = smooth_trajectory(n)
        reps = repeats if n <= 100_000 else 1
        t, level = median_time(reps, hcc.levels, Z)
        tracemalloc.start()
        hcc.levels(Z)
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        b = np.flatnonzero(level > 1.0)
        naive = "-"
        if n <= 10_000:
            tn, naive_bounds = median_time(1, oracle.boundaries, Z)
            assert np.array_equal(naive_bounds, b)
            naive = f"{tn:.2f}"
        growth = f"{t / previous:.1f}x" if previous else ""
        previous = t
        rows.append([f"{n:,}", f"{t:.3f}", f"{t / n * 1e6:.1f}", growth, naive, f"{peak / 2**20:.0f}", b.size])
    header = ["rows (k=8)", "levels s", "us/row", "growth x10", "naive s (t=1)", "peak MiB", "boundaries at 90°"]
    return table(header, rows)


def group_table() -> str:
    """``core.group`` over takes of repeated work holding 10,000 primitives between them."""
    import repetitions

    takes, count, seed = [], 0, 0
    while count < 10_000:
        take = repetitions.generate("mixed", 1000 + seed)
        seed += 1
        if take.skeleton != "3dsmax":
            continue
        seg = core.segment(take.features, take.fps)
        takes.append((take.features, seg))
        count += len(seg.segments)
    tracemalloc.start()
    start = time.perf_counter()
    found = core.group(takes)
    seconds = time.perf_counter() - start
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    kinds = len({k for f in found for k in f.tolist()})
    return table(["takes", "primitives", "kinds", "seconds", "peak memory (MB)"],
                 [[str(len(takes)), f"{count:,}", str(kinds), f"{seconds:.2f}", f"{peak / 1e6:.0f}"]])  # fmt: skip


def level_table() -> str:
    """Detect and the switch to the repetition level on a 27-minute take of repeated work (100,000 frames)."""
    import repetitions

    take = repetitions.generate("mixed", 0, seconds=1600)
    start = time.perf_counter()
    seg = core.segment(take.features, take.fps)
    detect = time.perf_counter() - start
    start = time.perf_counter()
    switched = seg.at(level="repetition")
    switch = time.perf_counter() - start
    return table(["frames", "primitives", "repetitions", "Detect s", "level switch s", "switch / Detect"],
                 [[f"{len(take.features):,}", str(len(seg.segments)), str(switched.repetition_count),
                   f"{detect:.2f}", f"{switch:.2f}", f"{switch / detect:.2f}"]])  # fmt: skip


def levels_cost_table(repeats: int = 5) -> str:
    """What the repetition and activity levels add to Detect on the CMU-sized take: ``core.segment``'s own
    timings at the repetition level (median of runs), the activities and the repetition level's structure
    (kinds, bouts, loops) beside the whole."""
    X, fps = cmu_take("quaternion")
    runs = [core.segment(X, fps, level="repetition").timings for _ in range(repeats)]
    acts, reps, total = (float(np.median([t[k] for t in runs])) for k in ("activities", "kinds", "total"))
    return table(["frames", "activities ms", "repetition level ms", "Detect ms", "both / Detect"],
                 [[f"{len(X):,}", f"{acts * 1e3:.0f}", f"{reps * 1e3:.0f}", f"{total * 1e3:.0f}",
                   f"{(acts + reps) / total:.2f}"]])  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="stop the scaling table at 10^5 rows")
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    print("core.segment on a CMU-sized take, HCC fast vs naive (median of runs):")
    print(pipeline_table(args.repeats))
    print("targets: 6250 x 93 (euler) segment <= 100 ms and speed-up >= 30x")
    print()
    sizes = [1_000, 10_000, 100_000] + ([] if args.quick else [1_000_000])
    print("core.hcc.levels alone (the whole hierarchy), smooth 8-D trajectories:")
    print(scaling_table(sizes, max(3, args.repeats // 2)))
    print("targets: 10^5 rows <= 4 s; peak memory growing linearly (O(n k))")
    print()
    print("core.group (kinds across takes) on 10,000 primitives:")
    print(group_table())
    print("targets: <= 5 s and <= 1 GB")
    print()
    print("the repetition level from the cache on a take of 100,000 frames:")
    print(level_table())
    print("target: <= 1 s")
    print()
    print("the repetition and activity levels inside Detect, on the CMU-sized take:")
    print(levels_cost_table())
    print("target: both <= half of Detect")


if __name__ == "__main__":
    main()
