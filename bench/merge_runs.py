"""How much of HCC's merge order could run in batches?  A measurement for future speed work.

    .venvs/dev/bin/python bench/merge_runs.py

Replays HCC (same order as ``core.hcc``) and records, for every merge, when the
distance it merged at was computed.  A run of merges that all use distances
already known when the run began is what an exact batched HCC could do in one
vectorised step (merges in a run never share a cluster).  Prints the run lengths.
"""

from __future__ import annotations

import heapq
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE.parent), str(HERE)]

import speed  # noqa: E402

import core  # noqa: E402
from core import cosine, hcc, hcc_naive  # noqa: E402


def merge_birth_times(Z: np.ndarray) -> list[int]:
    """For each merge in HCC order, the merge index at which its distance was computed (-1: initially)."""
    m = len(Z) - 1
    slope = {i: v for i, v in enumerate(np.diff(Z, axis=0))}
    nxt, prv, end = {i: i + 1 for i in range(m)}, {i: i - 1 for i in range(m)}, {i: i for i in range(m)}

    def dist(a: int, b: int) -> float:
        return float(cosine.distance(slope[a], slope[b])[0])

    right = {i: dist(i, i + 1) for i in range(m - 1)}
    born = dict.fromkeys(right, -1)
    heap = [(d, a) for a, d in right.items() if d <= 1]
    heapq.heapify(heap)
    births: list[int] = []
    while heap:
        d, a = heapq.heappop(heap)
        if right.get(a) != d:
            continue
        b = nxt[a]
        births.append(born[a])
        end[a] = end[b]
        slope[a] = hcc_naive.slope(Z, a, end[a] + 1)
        nxt[a] = after = nxt[b]
        right.pop(b, None)
        for left, rightside in ((a, after), (prv[a], a)):
            if left < 0 or rightside >= m:
                right.pop(left, None)
                continue
            if rightside == after:
                prv[after] = a
            right[left] = dist(left, rightside)
            born[left] = len(births) - 1
            if right[left] <= 1:
                heapq.heappush(heap, (right[left], left))
    return births


def runs(births: list[int]) -> list[int]:
    out, i = [], 0
    while i < len(births):
        j = i
        while j < len(births) and births[j] < i:
            j += 1
        out.append(max(1, j - i))
        i = max(j, i + 1)
    return out


def main() -> None:
    X, fps = speed.cmu_take("euler")
    for name, Z in (
        ("CMU 3000 x 93 (k=3)", core.segment(X[:3000], fps).trajectory),
        ("smooth 3000 x 8", speed.smooth_trajectory(3000)),
    ):
        births = merge_birth_times(Z)
        assert len(births) == len(Z) - 2 - hcc.boundaries(Z).size  # as many merges as core.hcc
        r = runs(births)
        summary = f"run length mean {np.mean(r):.1f}, median {np.median(r):.0f}"
        print(f"{name}: {len(births)} merges in {len(r)} runs; {summary}")


if __name__ == "__main__":
    main()
