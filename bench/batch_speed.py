"""Batch throughput: takes per minute over the bundled takes, one Blender per take against the worker pool.

    .venvs/dev/bin/python bench/batch_speed.py [--jobs 2] [--rounds 3]

Both runs use ``mocapseg_batch`` itself with ``--force`` into a scratch
folder, in the same process, alternating; ``--worker-takes 1`` starts a
fresh Blender for every take (what the batch did before it kept workers).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TAKES = sorted((ROOT / "tests" / "data").glob("*.bvh"))


def minute_rate(jobs: int, worker_takes: int, copies: int, out: Path) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        library = Path(tmp)
        for i in range(copies):  # several copies, so there are enough takes to keep every worker busy
            (library / f"set{i}").mkdir()
            for p in TAKES:
                (library / f"set{i}" / p.name).write_bytes(p.read_bytes())
        command = [sys.executable, "-m", "mocapseg_batch", "--force", "--jobs", str(jobs), "--worker-takes",
                   str(worker_takes), "--out", str(out), str(library)]  # fmt: skip
        t0 = time.perf_counter()
        proc = subprocess.run(command, cwd=ROOT, capture_output=True, text=True)
        seconds = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(proc.stderr[-2000:])
    return copies * len(TAKES) / seconds * 60


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--copies", type=int, default=3, help="copies of the bundled takes per run")
    args = ap.parse_args()
    rates: dict[str, list[float]] = {"one Blender per take": [], "worker pool": []}
    with tempfile.TemporaryDirectory() as out:
        for _ in range(args.rounds):
            rates["one Blender per take"].append(minute_rate(args.jobs, 1, args.copies, Path(out) / "a"))
            rates["worker pool"].append(minute_rate(args.jobs, 0, args.copies, Path(out) / "b"))
    takes = args.copies * len(TAKES)
    print(f"{takes} takes ({len(TAKES)} bundled CMU takes x {args.copies}), --jobs {args.jobs}, {args.rounds} rounds")
    for name, values in rates.items():
        print(f"{name:>22}: {statistics.median(values):6.1f} takes/min (runs: {', '.join(f'{v:.1f}' for v in values)})")
    ratio = statistics.median(rates["worker pool"]) / statistics.median(rates["one Blender per take"])
    print(f"{'speed-up':>22}: {ratio:.2f}x")


if __name__ == "__main__":
    main()
