"""Segment whole folders of BVH takes: import, detect, mark, optionally split, save, summarise.

Started through ``mocapseg_batch.py`` at the root of the checkout.  The
parent process only plans, spawns one worker process per take (``--jobs`` at
a time) and collects what each wrote, so a crash or a bad file costs one take
and never the run.  Each worker uses the same :mod:`.api` as the operators.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from .parameters import DETECTION, DETECTION_NAMES, OUTPUT, Parameter

SUMMARY_CSV = "summary.csv"
CSV_FIELDS = ("take", "status", "source", "frames", "fps", "boundaries", "components", "seconds", "error")


# --- arguments -----------------------------------------------------------------------------------


def _flag(p: Parameter) -> str:
    return "--" + p.name.replace("_", "-")


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="mocapseg_batch",
        description="Cut BVH takes into motion primitives: one .blend with markers, a JSON per take, one CSV.",
    )
    ap.add_argument("inputs", nargs="*", type=Path, help="BVH files or folders (searched recursively)")
    ap.add_argument("--out", type=Path, default=Path("out"), help="output folder (default: out)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="takes in parallel (default: cores)")
    ap.add_argument("--force", action="store_true", help="redo takes whose outputs are newer than their input")
    ap.add_argument("--split", action="store_true", help="also split each take into one action per primitive")
    ap.add_argument("--plots", action="store_true", help="also draw a PNG per take (needs matplotlib)")
    for p in (*DETECTION, *OUTPUT):
        if isinstance(p.default, bool):
            ap.add_argument(_flag(p), dest=p.name, action="store_true", help=p.help)
            continue
        kind = type(p.default)
        ap.add_argument(
            _flag(p),
            dest=p.name,
            type=kind,
            default=p.default,
            choices=p.choices or None,
            help=f"{p.help} (default: {p.default})".replace("%", "%%"),
        )
    ap.add_argument("--worker", type=Path, help=argparse.SUPPRESS)
    ap.add_argument("--name", help=argparse.SUPPRESS)
    return ap


def parameters(args: argparse.Namespace) -> dict[str, object]:
    return {p.name: getattr(args, p.name) for p in (*DETECTION, *OUTPUT)}


# --- planning (parent) ---------------------------------------------------------------------------


@dataclass
class Job:
    source: Path
    name: str

    def outputs(self, out: Path) -> tuple[Path, Path]:
        return out / f"{self.name}.json", out / f"{self.name}.blend"


def find_takes(inputs: list[Path]) -> list[Job]:
    """Every BVH under ``inputs``, each with an output name unique in the run."""
    files: list[Path] = []
    for item in inputs:
        if item.is_dir():
            files.extend(sorted(p for p in item.rglob("*") if p.suffix.lower() == ".bvh"))
        else:
            files.append(item)
    jobs, seen = [], set()
    for path in files:
        name = path.stem
        if name in seen:
            name = f"{path.parent.name}_{path.stem}"
        while name in seen:
            name += "_"
        seen.add(name)
        jobs.append(Job(path, name))
    return jobs


def up_to_date(job: Job, out: Path) -> bool:
    try:
        src = job.source.stat().st_mtime
        return all(p.stat().st_mtime > src for p in job.outputs(out))
    except FileNotFoundError:
        return False


def worker_command(script: Path) -> list[str]:
    """How to start one more Blender: the Blender binary, or this Python for the bpy module."""
    import bpy

    if bpy.app.binary_path and Path(bpy.app.binary_path).name.lower().startswith("blender"):
        return [bpy.app.binary_path, "--background", "--python", str(script), "--"]
    return [sys.executable, str(script)]


def run(args: argparse.Namespace, script: Path) -> int:
    if args.worker:
        return work(args)
    jobs = find_takes(args.inputs)
    if not jobs:
        print("mocapseg_batch: no BVH files found in " + ", ".join(map(str, args.inputs)), file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    command = worker_command(script)
    passthrough = _passthrough(args)
    rows: list[dict[str, object]] = []
    done = 0
    start = time.perf_counter()

    def one(job: Job) -> dict[str, object]:
        json_path, _ = job.outputs(args.out)
        if not args.force and up_to_date(job, args.out):
            row = _row_from_json(job, json_path, "skipped")
        else:
            for stale in job.outputs(args.out):
                stale.unlink(missing_ok=True)
            t0 = time.perf_counter()
            proc = subprocess.run(
                [*command, "--worker", str(job.source), "--name", job.name, "--out", str(args.out), *passthrough],
                capture_output=True,
                text=True,
            )
            if proc.returncode == 0 and json_path.exists():
                row = _row_from_json(job, json_path, "ok")
            else:
                error = _last_error(proc.stderr + proc.stdout) or f"worker exited with status {proc.returncode}"
                row = {"take": job.name, "status": "failed", "source": str(job.source), "error": error}
                row["seconds"] = round(time.perf_counter() - t0, 3)
        return row

    with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        for row in pool.map(one, jobs):
            done += 1
            rows.append(row)
            detail = (
                f"{row.get('boundaries', '?')} boundaries" if row["status"] != "failed" else f"FAILED: {row['error']}"
            )
            print(
                f"[{done}/{len(jobs)}] {row['take']}: {row['status']}, {detail}, {row.get('seconds', 0)} s", flush=True
            )
    with open(args.out / SUMMARY_CSV, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=CSV_FIELDS, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    failed = [r for r in rows if r["status"] == "failed"]
    print(
        f"mocapseg_batch: {len(rows) - len(failed)} of {len(rows)} takes done in {time.perf_counter() - start:.1f} s; "
        f"summary in {args.out / SUMMARY_CSV}",
        flush=True,
    )
    return 1 if failed else 0


def _passthrough(args: argparse.Namespace) -> list[str]:
    out: list[str] = []
    for p in (*DETECTION, *OUTPUT):
        value = getattr(args, p.name)
        if isinstance(p.default, bool):
            if value:
                out.append(_flag(p))
        else:
            out += [_flag(p), str(value)]
    return out + (["--split"] if args.split else []) + (["--plots"] if args.plots else [])


def _row_from_json(job: Job, path: Path, status: str) -> dict[str, object]:
    data = json.loads(path.read_text())
    return {
        "take": job.name,
        "status": status,
        "source": data["source"],
        "frames": data["frames"],
        "fps": round(data["fps"], 3),
        "boundaries": len(data["boundaries"]["frames"]),
        "components": data["components"],
        "seconds": round(data["timings"]["take"], 3),
        "error": "",
    }


def _last_error(text: str) -> str:
    """The worker's own message if it left one, else the last error line of a crash."""
    lines = [line.strip() for line in text.splitlines() if line.strip()]
    ours = [line for line in lines if line.startswith("mocapseg_batch: ")]
    if ours:
        return ours[-1].removeprefix("mocapseg_batch: ")
    errors = [line for line in lines if "Error" in line]
    return (errors or lines or [""])[-1]


# --- one take (worker) ---------------------------------------------------------------------------


def work(args: argparse.Namespace) -> int:
    """Import one take, segment it, write markers, split if asked, save the .blend and its JSON."""
    import bpy

    from . import api

    t0 = time.perf_counter()
    source = args.worker.resolve()
    params = parameters(args)
    json_path, blend_path = Job(source, args.name).outputs(args.out.resolve())
    try:
        if not source.is_file() or source.stat().st_size == 0:
            raise api.ActionError(f"{source.name} is empty or missing")
        bpy.ops.wm.read_homefile(use_empty=True)
        try:
            result = bpy.ops.import_anim.bvh(filepath=str(source), update_scene_fps=True)
        except (RuntimeError, ValueError, IndexError, KeyError) as exc:
            reason = str(exc).strip().splitlines()[-1] if str(exc).strip() else exc.__class__.__name__
            raise api.ActionError(f"{source.name} is not a readable BVH file ({reason})") from None
        if result != {"FINISHED"}:
            raise api.ActionError(f"{source.name}: the BVH importer gave up")
        scene = bpy.context.scene
        obj = bpy.context.view_layer.objects.active
        seg = api.segment(obj, scene=scene, **{k: params[k] for k in DETECTION_NAMES})
        api.write_markers(scene, seg, params["marker_prefix"])
        made = []
        if args.split:
            made = [
                a.name
                for a in api.split(
                    obj,
                    seg,
                    name_template=params["name_template"],
                    start_at_one=params["start_at_one"],
                    nla=params["nla"],
                )
            ]
        bpy.ops.wm.save_as_mainfile(filepath=str(blend_path))
        fps = seg.fps
        frames = seg.boundary_frames.tolist()
        summary = {
            "source": str(source),
            "fps": fps,
            "frames": seg.frames,
            "frame_range": [seg.first_frame, seg.first_frame + seg.frames - 1],
            "parameters": params,
            "boundaries": {"frames": frames, "seconds": [(f - seg.first_frame) / fps for f in frames]},
            "segments": [[a + seg.first_frame, b + seg.first_frame] for a, b in seg.segments],
            "components": seg.components,
            "explained_variance": seg.explained_variance,
            "actions": made,
            "timings": {**seg.timings, "take": time.perf_counter() - t0},
            "blend": str(blend_path),
        }
        if args.plots:
            from .plot import draw_take

            summary["plot"] = str(draw_take(seg, args.out.resolve() / f"{args.name}.png", title=source.name))
        json_path.write_text(json.dumps(summary, indent=2))
    except api.ActionError as exc:
        print(f"mocapseg_batch: {exc}", file=sys.stderr)
        return 1
    return 0


def main(argv: list[str], script: Path) -> int:
    return run(parser().parse_args(argv), script)
