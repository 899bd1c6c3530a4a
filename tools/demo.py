"""The demo: segment every bundled CMU take with the batch script and show what came out.

    make demo

Leaves in ``out/``: one .blend per take (markers, primitive actions, NLA
strips), a JSON per take, ``summary.csv`` and a PNG per take.
"""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "out"


def main() -> int:
    command = [
        sys.executable, "-m", "mocapseg_batch", "--out", str(OUT), "--jobs", "2",
        "--split", "--nla", "--plots", "--force", str(ROOT / "tests" / "data"),
    ]  # fmt: skip
    proc = subprocess.run(command, cwd=ROOT, capture_output=True, text=True)
    progress = [line for line in proc.stdout.splitlines() if line.startswith(("[", "mocapseg_batch:"))]
    print("\n".join(progress))
    if proc.returncode != 0:
        print(proc.stderr[-3000:], file=sys.stderr)
        return proc.returncode
    with open(OUT / "summary.csv") as fh:
        rows = list(csv.DictReader(fh))
    print()
    print(
        f"{'take':<10} {'frames':>7} {'fps':>5} {'boundaries':>10} {'per second':>10} {'components':>10} {'seconds':>8}"
    )
    for r in rows:
        per_s = int(r["boundaries"]) / (int(r["frames"]) / float(r["fps"]))
        print(
            f"{r['take']:<10} {r['frames']:>7} {float(r['fps']):>5.0f} {r['boundaries']:>10} {per_s:>10.2f} "
            f"{r['components']:>10} {float(r['seconds']):>8.2f}"
        )
    print(f"\nOutputs in {OUT}: .blend, .json and .png per take, summary.csv")
    return 0


if __name__ == "__main__":
    sys.exit(main())
