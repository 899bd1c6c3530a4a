"""Batch segmentation of BVH takes with mocapseg: import, detect, mark, optionally split, save, summarise.

    blender --background --python mocapseg_batch.py -- [options] FILES_OR_FOLDERS...
    python -m mocapseg_batch [options] FILES_OR_FOLDERS...     (bpy module, from the checkout)

Run with --help for every option; the segmentation options are the fields of
``core.Settings``, with its defaults.  The parent process only plans, spawns
one worker process per take (``--jobs`` at a time) and collects what each
wrote, so a crash or a bad file costs one take and never the run.  Each
worker gets its job as JSON and uses the same ``api`` as the operators.
Under Blender the add-on comes from the installed extension; with the bpy
module, from this checkout installed in the venv (``pip install -e .``).
"""

from __future__ import annotations

import argparse
import csv
import importlib
import json
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).resolve()
SUMMARY_CSV = "summary.csv"
CSV_FIELDS = ("take", "status", "source", "frames", "fps", "boundaries", "components", "seconds", "error")
READ_OPTIONS = {"bones": "ALL", "include_root_location": False, "fps": 0.0}
OUTPUT_OPTIONS = {"marker_prefix": "prim_", "name_template": "{action}_prim{index:03d}", "start_at_one": False,
                  "nla": False}  # fmt: skip


def package():
    """The mocapseg package: the installed extension under Blender, else this checkout (``pip install -e .``)."""
    import bpy

    for repo in bpy.context.preferences.extensions.repos:
        name = f"bl_ext.{repo.module}.mocapseg"
        try:
            return importlib.import_module(name)
        except ImportError:
            continue
    return importlib.import_module("mocapseg")


# --- arguments -----------------------------------------------------------------------------------


def _flag(name: str) -> str:
    return "--" + name.replace("_", "-")


def parser(core) -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="mocapseg_batch",
        description="Cut BVH takes into motion primitives: one .blend with markers, a JSON per take, one CSV.",
    )
    ap.add_argument("inputs", nargs="*", type=Path, help="BVH files or folders (searched recursively)")
    ap.add_argument("--out", type=Path, default=Path("out"), help="output folder (default: out)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="takes in parallel (default: cores)")
    ap.add_argument("--force", action="store_true", help="redo takes whose outputs are newer than their input")
    ap.add_argument("--split", action="store_true", help="also split each take into one action per primitive")
    ap.add_argument("--plots", action="store_true", help="also draw a PNG per take (needs matplotlib, dev venv)")
    for name in core.settings.FIELDS:
        d = core.settings.describe(name)
        ap.add_argument(
            _flag(name),
            dest=name,
            type=type(d["default"]),
            default=d["default"],
            choices=d["choices"] or None,
            help=f"{d['help']} (default: {d['default']})".replace("%", "%%"),
        )
    ap.add_argument("--bones", choices=("ALL", "SELECTED"), default="ALL", help="bones to read (default: ALL)")
    ap.add_argument("--include-root-location", action="store_true", help="add the root bone's location curves")
    ap.add_argument("--fps", type=float, default=0.0, help="frame rate of the takes; 0 (default) reads each file's")
    ap.add_argument("--marker-prefix", default="prim_", help="marker names: prefix + number (default: prim_)")
    ap.add_argument("--name-template", default=OUTPUT_OPTIONS["name_template"], help="primitive action names")
    ap.add_argument("--start-at-one", action="store_true", help="move every primitive to start at frame 1")
    ap.add_argument("--nla", action="store_true", help="lay the primitives out as NLA strips (with --split)")
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    return ap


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


def worker_command() -> list[str]:
    """How to start one more Blender: the Blender binary, or this Python for the bpy module."""
    import bpy

    if bpy.app.binary_path and Path(bpy.app.binary_path).name.lower().startswith("blender"):
        return [bpy.app.binary_path, "--background", "--python", str(HERE), "--"]
    return [sys.executable, str(HERE)]


def run(args: argparse.Namespace, core) -> int:
    jobs = find_takes(args.inputs)
    if not jobs:
        print("mocapseg_batch: no BVH files found in " + ", ".join(map(str, args.inputs)), file=sys.stderr)
        return 2
    try:
        settings = core.Settings(**{name: getattr(args, name) for name in core.settings.FIELDS})
    except ValueError as exc:
        print(f"mocapseg_batch: {exc}", file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    command = worker_command()
    task = {
        "settings": settings.to_dict(),
        "read": {k: getattr(args, k) for k in READ_OPTIONS},
        "output": {k: getattr(args, k) for k in OUTPUT_OPTIONS},
        "split": args.split,
        "plots": args.plots,
        "out": str(args.out.resolve()),
    }
    rows: list[dict[str, object]] = []
    start = time.perf_counter()

    def one(job: Job) -> dict[str, object]:
        json_path, _ = job.outputs(args.out)
        if not args.force and up_to_date(job, args.out):
            return _row_from_json(job, json_path, "skipped")
        for stale in job.outputs(args.out):
            stale.unlink(missing_ok=True)
        t0 = time.perf_counter()
        spec = json.dumps({**task, "source": str(job.source.resolve()), "name": job.name})
        proc = subprocess.run([*command, "--worker", spec], capture_output=True, text=True)
        if proc.returncode == 0 and json_path.exists():
            return _row_from_json(job, json_path, "ok")
        error = _last_error(proc.stderr + proc.stdout) or f"worker exited with status {proc.returncode}"
        return {"take": job.name, "status": "failed", "source": str(job.source), "error": error,
                "seconds": round(time.perf_counter() - t0, 3)}  # fmt: skip

    with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        for done, row in enumerate(pool.map(one, jobs), start=1):
            rows.append(row)
            detail = (
                f"{row.get('boundaries', '?')} boundaries" if row["status"] != "failed" else f"FAILED: {row['error']}"
            )
            print(f"[{done}/{len(jobs)}] {row['take']}: {row['status']}, {detail}, {row.get('seconds', 0)} s",
                  flush=True)  # fmt: skip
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


def work(task: dict, mocapseg) -> int:
    """Import one take, segment it, write markers, split if asked, save the .blend and its JSON."""
    import bpy

    api = importlib.import_module(f"{mocapseg.__name__}.mocapseg_addon.api")
    core = importlib.import_module(f"{mocapseg.__name__}.core")
    t0 = time.perf_counter()
    source, out = Path(task["source"]), Path(task["out"])
    json_path, blend_path = Job(source, task["name"]).outputs(out)
    output = task["output"]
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
        seg = api.segment(obj, core.Settings(**task["settings"]), scene=scene, **task["read"])
        api.write_markers(scene, seg, output["marker_prefix"])
        made = []
        if task["split"]:
            made = [
                a.name
                for a in api.split(
                    obj, seg, name_template=output["name_template"], start_at_one=output["start_at_one"],
                    nla=output["nla"],
                )
            ]  # fmt: skip
        bpy.ops.wm.save_as_mainfile(filepath=str(blend_path))
        frames = seg.boundary_frames.tolist()
        summary = {
            "source": str(source),
            "fps": seg.fps,
            "frames": seg.frames,
            "frame_range": [seg.first_frame, seg.first_frame + seg.frames - 1],
            "parameters": {**seg.settings.to_dict(), **task["read"], **output},
            "boundaries": {
                "frames": frames,
                "seconds": [(f - seg.first_frame) / seg.fps for f in frames],
                "strengths": seg.strengths.round(3).tolist(),
            },
            "segments": [list(s) for s in seg.segment_frames],
            "components": seg.components,
            "explained_variance": seg.explained_variance,
            "actions": made,
            "timings": {**seg.timings, "take": time.perf_counter() - t0},
            "blend": str(blend_path),
        }
        if task["plots"]:
            try:
                plot = importlib.import_module(f"{mocapseg.__name__}.dev.plot")
            except ImportError as exc:
                raise api.ActionError(f"--plots needs the checkout's dev tools and matplotlib ({exc})") from None
            png = out / f"{task['name']}.png"
            summary["plot"] = str(plot.draw_take(seg, png, title=source.name, prefix=output["marker_prefix"]))
        json_path.write_text(json.dumps(summary, indent=2))
    except api.ActionError as exc:
        print(f"mocapseg_batch: {exc}", file=sys.stderr)
        return 1
    return 0


def script_arguments(argv: list[str]) -> list[str]:
    """Blender passes its own arguments first; ours follow ``--``."""
    return argv[argv.index("--") + 1 :] if "--" in argv else argv[1:]


def main() -> int:
    try:
        import bpy  # noqa: F401
        import scipy  # noqa: F401
    except ImportError as exc:
        print(
            f"mocapseg_batch: {exc.name} is missing. Run inside Blender with the mocapseg extension installed, "
            "or in a Python with the bpy module, scipy and this checkout (see README).",
            file=sys.stderr,
        )
        return 2
    mocapseg = package()
    core = importlib.import_module(f"{mocapseg.__name__}.core")
    args = parser(core).parse_args(script_arguments(sys.argv))
    if args.worker:
        return work(json.loads(args.worker), mocapseg)
    return run(args, core)


if __name__ == "__main__":
    sys.exit(main())
