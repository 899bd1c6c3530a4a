"""Batch segmentation of BVH takes with mocapseg: import, detect, mark, optionally split and export, save, summarise.

    blender --background --python mocapseg_batch.py -- [options] FILES_OR_FOLDERS...
    python -m mocapseg_batch [options] FILES_OR_FOLDERS...     (bpy module, from the checkout)

Run with --help for every option; the segmentation options are the fields of
``core.Settings``, with its defaults.  Exit status: 0 every take done (or
already up to date), 1 some takes failed (each is a row of ``summary.csv``
with its cause), 2 bad usage (one message, nothing done), 130 stopped by
SIGINT (Ctrl-C) and 143 by SIGTERM: no new take starts, the takes in flight
are stopped (rows ``interrupted``), no partial file stays, and
``summary.csv`` holds what was done.

This process only plans and collects: ``--jobs`` long-lived Blender workers
(``mocapseg_batch_worker.py``) take the takes one after another, each from
factory settings.  A take whose worker crashes or overruns ``--timeout`` is
that take's failure; the worker is replaced and the run goes on.  A take is
skipped only when its input (size, modification time, SHA-256), every option
and the mocapseg version match what its JSON records and every output it
needs is there and complete.
"""

from __future__ import annotations

import argparse
import csv
import glob
import hashlib
import importlib
import io
import json
import math
import os
import queue
import signal
import subprocess
import sys
import tempfile
import threading
import time
import tomllib
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path

HERE = Path(__file__).resolve()
WORKER = HERE.with_name("mocapseg_batch_worker.py")
RESULT = "@@mocapseg-result "
SUMMARY_CSV = "summary.csv"
CSV_FIELDS = ("take", "status", "source", "frames", "fps", "boundaries", "components", "level", "repetitions", "loops",
              "seconds", "error")  # fmt: skip
LIBRARY_JSON = "library.json"
READ_OPTIONS = ("bones", "include_root_location", "fps")
OUTPUT_OPTIONS = ("marker_prefix", "name_template", "start_at_one", "nla")
EXPORTS = {"gltf": ".gltf", "fbx": ".fbx"}
OK, FAILED, USAGE = 0, 1, 2
#: the exit status after a signal stopped the run: 128 + its number, as shells report it
STOPPED = {signal.SIGINT: 130, signal.SIGTERM: 143}
READY = "@@mocapseg-ready"
#: seconds a worker may take to start Blender and load mocapseg, not counted in --timeout
STARTUP_TIMEOUT = 300.0


def package():
    """The mocapseg package: the installed extension under Blender, else this checkout (``pip install -e .``)."""
    import bpy

    for repo in bpy.context.preferences.extensions.repos:
        try:
            return importlib.import_module(f"bl_ext.{repo.module}.mocapseg")
        except ImportError:
            continue
    return importlib.import_module("mocapseg")


def printable(text: str) -> str:
    """A name that may hold undecodable bytes (kept as surrogates), safe to print and to write as UTF-8."""
    return text.encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace")


# --- options -------------------------------------------------------------------------------------------


def _flag(name: str) -> str:
    return "--" + name.replace("_", "-")


def parser(core) -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="mocapseg_batch",
        description="Cut BVH takes into motion primitives: one .blend with markers, a JSON per take, one CSV.",
        epilog="Exit status: 0 all takes done or up to date, 1 some takes failed, 2 bad usage.",
    )
    ap.add_argument("inputs", nargs="*", type=Path, help="BVH files or folders (searched recursively)")
    ap.add_argument("--out", type=Path, default=Path("out"), help="output folder (default: out)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                    help="worker processes, at most one per core (default: cores)")  # fmt: skip
    ap.add_argument("--force", action="store_true", help="redo every take, even those up to date")
    ap.add_argument("--split", action="store_true", help="also split each take into one action per primitive")
    ap.add_argument("--export", action="append", choices=tuple(EXPORTS), default=[],
                    help="also write <take>.gltf / <take>.fbx with one clip per primitive (needs --split)")  # fmt: skip
    ap.add_argument("--plots", action="store_true", help="also draw a PNG per take (needs matplotlib, dev venv)")
    ap.add_argument("--timeout", type=float, default=900.0,
                    help="seconds one take's own work may take, Blender's start-up aside (default: 900)")  # fmt: skip
    ap.add_argument("--worker-takes", type=int, default=0,
                    help="start a fresh worker after this many takes (default 0: never)")  # fmt: skip
    for name in core.settings.FIELDS:
        d = core.settings.describe(name)
        shown = "the method's own" if d["default"] is None else d["default"]
        ap.add_argument(
            _flag(name),
            dest=name,
            type=float if d["default"] is None else type(d["default"]),
            default=d["default"],
            choices=d["choices"] or None,
            help=f"{d['help']} (default: {shown})".replace("%", "%%"),
        )
    ap.add_argument("--bones", default="ALL", help="ALL (default); a batch has no bone selection")
    ap.add_argument("--include-root-location", action="store_true", help="add the root bone's location curves")
    ap.add_argument("--fps", type=float, default=0.0, help="frame rate of the takes; 0 (default) reads each file's")
    ap.add_argument("--marker-prefix", default="prim_", help="marker names: prefix + number (default: prim_)")
    ap.add_argument("--name-template", default="{action}_prim{index:03d}_k{kind}",
                    help="primitive action names; fields {action}, {index}, {start}, {end}, {kind}, {repetition}")
    ap.add_argument("--library", action="store_true",
                    help="group the segments of every take of the run into one set of kinds: library.json")
    ap.add_argument("--start-at-one", action="store_true", help="move every primitive to start at frame 1")
    ap.add_argument("--nla", action="store_true", help="lay the primitives out as NLA strips (needs --split)")
    return ap


def check(args: argparse.Namespace, core) -> tuple[object | None, str | None]:
    """The run's ``core.Settings``, or what is wrong with the options (before any work starts)."""
    if not args.inputs:
        return None, "no inputs: give BVH files or folders"
    try:
        settings = core.Settings(**{name: getattr(args, name) for name in core.settings.FIELDS})
    except ValueError as exc:
        return None, str(exc)
    if not math.isfinite(args.fps) or args.fps < 0:
        return None, f"--fps must be 0 (each file's rate) or a positive number, got {args.fps}"
    if args.bones != "ALL":
        return None, f"--bones {args.bones}: a batch has no bone selection; only ALL is possible"
    if args.nla and not args.split:
        return None, "--nla lays out the primitives of --split: add --split"
    if args.export and not args.split:
        return None, "--export writes one clip per primitive action: add --split"
    if args.jobs < 1:
        return None, f"--jobs {args.jobs}: at least one worker is needed"
    if args.worker_takes < 0:
        return None, f"--worker-takes {args.worker_takes}: 0 (never restart a worker) or a positive count"
    if not (math.isfinite(args.timeout) and args.timeout > 0):
        return None, f"--timeout {args.timeout:g}: a positive number of seconds"
    if not args.marker_prefix:
        return None, "--marker-prefix must not be empty"
    try:
        args.name_template.format(action="take", index=1, start=1, end=2, kind=0, repetition=0)
    except (KeyError, IndexError, ValueError) as exc:
        return None, f"--name-template {args.name_template!r} is not valid: {exc}"
    out = args.out
    if out.exists() and not out.is_dir():
        return None, f"--out {out} is a file, not a folder"
    try:
        out.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(dir=out, prefix=".mocapseg-probe-")
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        return None, f"--out {out} cannot be written: {exc.strerror or exc}"
    return settings, None


# --- planning --------------------------------------------------------------------------------------------


@dataclass
class Take:
    source: Path
    name: str  # the output name: the path below its input folder, without the suffix
    root: str  # the input folder's name, to tell apart takes of the same name from two folders
    real: str = ""
    problem: str = ""
    record: dict = field(default_factory=dict)


def _explain(exc: OSError) -> str:
    return f"{exc.strerror or exc.__class__.__name__} ({printable(os.fsdecode(exc.filename or ''))})"


def find_takes(inputs: list[Path]) -> list[Take]:
    """Every BVH under ``inputs``, named after its path below the folder given, the same in any argument order.

    Symlinked folders are followed once each (a loop is entered once); a
    file reached twice is one take; an input that cannot be read is a take
    that fails with the reason.
    """
    found: list[Take] = []
    for item in inputs:
        try:
            is_dir = item.is_dir()
            if not is_dir:
                item.stat()
        except OSError as exc:
            found.append(Take(item, item.stem or item.name, item.parent.name, problem=_explain(exc)))
            continue
        if not is_dir:
            found.append(Take(item, item.stem, item.resolve().parent.name))
            continue
        root_name = item.resolve().name
        seen_dirs: set[tuple[int, int]] = set()
        for folder, dirs, files in os.walk(item, followlinks=True):
            st = os.stat(folder)
            if (st.st_dev, st.st_ino) in seen_dirs:
                dirs[:] = []
                continue
            seen_dirs.add((st.st_dev, st.st_ino))
            dirs.sort()
            for f in sorted(files):
                if f.lower().endswith(".bvh"):
                    path = Path(folder) / f
                    name = path.relative_to(item).with_suffix("").as_posix()
                    found.append(Take(path, name, root_name))
    for t in found:
        if not t.problem:
            try:
                t.real = os.path.realpath(t.source, strict=True)
                if not os.path.isfile(t.real):
                    t.problem = "not a file"
            except OSError as exc:
                t.problem = _explain(exc)
    # one take per real file, and names that do not depend on the order of the arguments
    found.sort(key=lambda t: (t.name, os.fsencode(t.source)))
    unique, reals = [], set()
    for t in found:
        if t.real and t.real in reals:
            continue
        reals.add(t.real)
        unique.append(t)
    names: dict[str, list[Take]] = {}
    for t in unique:
        names.setdefault(t.name, []).append(t)
    for same in names.values():
        if len(same) > 1:
            for i, t in enumerate(same):
                t.name = f"{t.root}/{t.name}" if len({x.root for x in same}) == len(same) else f"{t.name}-{i + 1}"
    return unique


def record(path: Path) -> dict:
    """What identifies the input's content: size, modification time and SHA-256."""
    st = os.stat(path)
    with open(path, "rb") as fh:
        digest = hashlib.file_digest(fh, "sha256").hexdigest()
    return {"size": st.st_size, "mtime_ns": st.st_mtime_ns, "sha256": digest}


def outputs_of(take: Take, out: Path, args: argparse.Namespace) -> dict[str, Path]:
    base = out / take.name
    paths = {"json": base.with_suffix(".json"), "blend": base.with_suffix(".blend")}
    if args.plots:
        paths["png"] = base.with_suffix(".png")
    for kind in args.export:
        paths[kind] = base.with_suffix(EXPORTS[kind])
    return paths


def files_of(paths: dict[str, Path]) -> set[Path]:
    """The files ``outputs_of`` stands for: a .gltf comes with its .bin."""
    return {*paths.values(), *([paths["gltf"].with_suffix(".bin")] if "gltf" in paths else [])}


def every_output(take: Take, out: Path) -> list[Path]:
    base = out / take.name
    return [base.with_suffix(s) for s in (".json", ".blend", ".png", ".gltf", ".bin", ".fbx")]


PARTIAL = ".*.partial-*"  # what atomic writes leave when killed: ``.<name>.partial-<pid><suffix>`` (and ``...blend@``)


def remove_partials(take: Take, out: Path) -> None:
    """Every temporary file a worker wrote for ``take``, which was stopped before it finished."""
    base = out / take.name
    for path in base.parent.glob(f".{glob.escape(base.name)}.partial-*"):
        path.unlink(missing_ok=True)


def sweep_partials(out: Path) -> None:
    """Every temporary file under ``out``, left by a run that was killed: one walk, not one search per take."""
    for folder, _, _ in os.walk(out):
        for path in Path(folder).glob(PARTIAL):
            path.unlink(missing_ok=True)


MAGIC = {".blend": (b"BLENDER", b"\x28\xb5\x2f\xfd", b"\x1f\x8b"), ".png": (b"\x89PNG",), ".fbx": (b"Kaydara FBX",)}


def complete(path: Path) -> bool:
    """Whether an output is there and whole (by its own format's header, or a full parse for JSON)."""
    try:
        if path.suffix in (".json", ".gltf"):
            data = json.loads(path.read_text())
            if path.suffix == ".gltf":
                buffer = path.with_name(data["buffers"][0]["uri"])
                return buffer.stat().st_size >= data["buffers"][0]["byteLength"]
            return True
        with open(path, "rb") as fh:
            return fh.read(16).startswith(MAGIC[path.suffix])
    except (OSError, ValueError, KeyError, IndexError):
        return False


def up_to_date(take: Take, paths: dict[str, Path], options: dict, version: str) -> bool:
    if not all(complete(p) for p in paths.values()):
        return False
    data = json.loads(paths["json"].read_text())
    if "library" in data and not {"columns", "centre"} <= data["library"].keys():
        return False  # a library record of an earlier version, without its skeleton or where it lies
    if "library" in data and data.get("level") == "activity" and "poses" not in data["library"]:
        return False  # nor its activities' poses
    return data.get("input") == take.record and data.get("options") == options and data.get("version") == version


# --- workers ---------------------------------------------------------------------------------------------


def worker_command(package_name: str) -> list[str]:
    """How to start one more Blender (the Blender binary, or this Python for the bpy module) using ``package_name``."""
    import bpy

    if bpy.app.binary_path and Path(bpy.app.binary_path).name.lower().startswith("blender"):
        return [bpy.app.binary_path, "--background", "--python", str(WORKER), "--", package_name]
    return [sys.executable, str(WORKER), package_name]


class Worker:
    """One long-lived Blender process and the lines it answers with.

    It says when it is ready (Blender started, mocapseg imported), so a
    take's timeout counts the take's own work only.
    """

    def __init__(self, command: list[str]) -> None:
        self.proc = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        self.answers: queue.Queue[dict | None] = queue.Queue()
        self.errors: deque[str] = deque(maxlen=20)
        self.takes = 0
        self.ready = threading.Event()
        threading.Thread(target=self._read, daemon=True).start()
        threading.Thread(target=self._drain, daemon=True).start()

    def _read(self) -> None:
        for raw in self.proc.stdout:
            line = raw.decode("utf-8", "replace")
            if line.startswith(READY):
                self.ready.set()
            elif RESULT in line:
                self.answers.put(json.loads(line.split(RESULT, 1)[1]))
        self.ready.set()
        self.answers.put(None)  # the process has gone

    def _drain(self) -> None:
        for raw in self.proc.stderr:
            self.errors.append(raw.decode("utf-8", "replace").rstrip())

    def ask(self, job: dict, timeout: float) -> dict:
        """The worker's answer to ``job``; a crash or a timeout becomes the take's error (and ends the worker)."""
        self.takes += 1
        if not self.ready.wait(STARTUP_TIMEOUT):
            self.stop()
            return {"error": f"the worker did not start within {STARTUP_TIMEOUT:g} s (it was stopped)"}
        try:
            self.proc.stdin.write((json.dumps(job) + "\n").encode())
            self.proc.stdin.flush()
            answer = self.answers.get(timeout=timeout)
        except queue.Empty:
            self.stop()
            return {"error": f"timed out after {timeout:g} s (the worker was stopped)"}
        except OSError:
            answer = None
        if answer is None:
            code = self.proc.wait()
            cause = f"killed by signal {-code}" if code < 0 else f"exited with status {code}"
            last = next((e for e in reversed(self.errors) if e.strip()), "")
            return {"error": f"the worker crashed ({cause})" + (f": {last}" if last else ""), "crashed": True}
        return answer

    def alive(self) -> bool:
        return self.proc.poll() is None

    def stop(self) -> None:
        if self.alive():
            self.proc.kill()
        self.proc.wait()

    def close(self) -> None:
        if self.alive():
            self.proc.stdin.close()
            try:
                self.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.stop()


class Stop:
    """SIGINT and SIGTERM: no new take starts and the workers in flight are stopped (``run_jobs`` asks)."""

    def __init__(self) -> None:
        self.signal: int | None = None
        self.workers: set[Worker] = set()
        self.lock = threading.Lock()

    def __call__(self, signum: int, frame) -> None:
        self.signal = signum
        with self.lock:
            for worker in self.workers:
                if worker.alive():
                    worker.proc.kill()

    def __bool__(self) -> bool:
        return self.signal is not None


def run_jobs(jobs: list[dict], args: argparse.Namespace, package_name: str, report, stop: Stop) -> None:
    """Hand ``jobs`` to ``--jobs`` workers; ``report(job, answer)`` for each as it finishes, until ``stop``."""
    todo: queue.Queue[dict] = queue.Queue()
    for job in jobs:
        todo.put(job)
    command = worker_command(package_name)

    def serve() -> None:
        worker = None
        while not stop:
            try:
                job = todo.get_nowait()
            except queue.Empty:
                break
            if worker is None or not worker.alive():
                try:
                    worker = Worker(command)
                except OSError as exc:
                    report(job, {"error": f"could not start a worker ({exc.strerror or exc}: {command[0]})"})
                    continue
                with stop.lock:
                    stop.workers.add(worker)
                if stop:  # the signal came while it started
                    worker.stop()
            report(job, worker.ask(job, args.timeout))
            if args.worker_takes and worker.takes >= args.worker_takes:
                worker.close()
                worker = None
        if worker is not None:
            worker.close()

    threads = [threading.Thread(target=serve) for _ in range(min(args.jobs, len(jobs)))]
    for t in threads:
        t.start()
    for t in threads:
        while t.is_alive():  # joined in slices, so the main thread is free to take a signal
            t.join(0.2)


# --- the run ---------------------------------------------------------------------------------------------


def atomic_write(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.partial-{os.getpid()}")
    tmp.write_text(text, encoding="utf-8", errors="backslashreplace")
    os.replace(tmp, path)


def row_from_summary(name: str, status: str, data: dict) -> dict:
    return {
        "take": printable(name), "status": status, "source": printable(data["source"]), "frames": data["frames"],
        "fps": round(data["fps"], 3), "boundaries": len(data["boundaries"]["frames"]),
        "components": data["components"], "seconds": round(data["timings"]["take"], 3), "error": "",
        **repetitions_of(data),
    }  # fmt: skip


def repetitions_of(data: dict) -> dict:
    """The take's level, how many repetitions it holds (in any bout) and, at the repetition level, how many of
    them are loops."""
    level = data.get("level", "primitive")
    loops = data.get("loop_count", "") if level == "repetition" else ""
    return {"level": level, "repetitions": data.get("repetition_count", ""), "loops": loops}


def write_library(out: Path, names: list[str], core) -> tuple[Path, int] | None:
    """``library.json``: one set of kinds for the segments of every take of the run (``--library``), with
    per kind how many segments, in which takes, and a representative one (nearest the kind's mean path).
    Takes of other skeletons (other bones) get kinds of their own (``core.grouping.by_skeleton``), listed
    under ``skeletons``.  Returns the file and how many skeletons it holds."""
    import numpy as np

    grouping = importlib.import_module(f"{core.__name__}.grouping")
    takes = []
    for name in names:
        try:
            data = json.loads((out / f"{name}.json").read_text())
        except (OSError, ValueError):
            continue
        if "library" in data:
            takes.append((name, data))
    if not takes:
        return None
    parts = [(np.array(d["library"]["scatter"]), np.array(d["library"]["basis"]),
              np.array(d["library"]["paths"]).reshape(len(d["segments"]), -1), np.array(d["library"]["centre"]))
             for _, d in takes]  # fmt: skip
    columns = [[tuple(c) for c in d["library"]["columns"]] for _, d in takes]  # each column's bone and channel
    found, shared, skeleton = grouping.by_skeleton(parts, columns, takes[0][1]["library"]["variance"])
    level = takes[0][1]["level"]
    if level == "activity":  # kinds of activity from their poses, as Group Takes gives them
        found = grouping.activity_kinds_by_skeleton([d["library"]["poses"] for _, d in takes], columns)
    elif level == "repetition":  # a take's kinds of repetition stay what its JSON says, numbered across takes
        fresh = 1 + max((int(k.max()) for k in found if len(k)), default=-1)
        kept = []
        for (_, data), kinds in zip(takes, found, strict=True):
            kept.append(grouping.keeping_own(kinds, data["kinds"], fresh))
            fresh = max(fresh, 1 + int(kept[-1].max()) if len(kept[-1]) else fresh)
        found = kept
    members: dict[int, list[tuple[str, int, np.ndarray, list[int]]]] = {}
    for (name, data), kinds, P in zip(takes, found, shared, strict=True):
        for j, k in enumerate(kinds.tolist()):
            members.setdefault(k, []).append((name, j, P[j], data["segments"][j]))
    of_kind = {int(k): s for kinds, s in zip(found, skeleton, strict=True) for k in kinds.tolist()}
    per_kind = []
    for k in sorted(members):
        group = members[k]
        mean = np.mean([p for *_, p, _ in group], axis=0)
        name, j, _, frames = min(group, key=lambda m: float(np.linalg.norm(m[2] - mean)))
        where: dict[str, list[int]] = {}
        for n, i, *_ in group:
            where.setdefault(n, []).append(i)
        per_kind.append({"kind": k, "count": len(group), "takes": where, "skeleton": of_kind[k],
                         "representative": {"take": name, "segment": j, "frames": frames}})  # fmt: skip
    skeletons = []
    for s in sorted(set(skeleton)):
        held = [i for i, x in enumerate(skeleton) if x == s]
        bones = dict.fromkeys(bone for bone, _ in min(tuple(columns[i]) for i in held))  # the order it is read in
        skeletons.append({"takes": sorted(takes[i][0] for i in held), "bones": list(bones)})
    library = {"takes": {name: kinds.tolist() for (name, _), kinds in zip(takes, found, strict=True)},
               "segments": {name: data["segments"] for name, data in takes},  # what stale_library checks
               "kinds": per_kind, "skeletons": skeletons}  # fmt: skip
    atomic_write(out / LIBRARY_JSON, json.dumps(library, indent=2))
    return out / LIBRARY_JSON, len(skeletons)


def stale_library(out: Path) -> str | None:
    """Remove ``library.json`` when it no longer describes the takes' segments (a take it lists was made
    again with other segments, failed, or is gone), so no file describes segments no take JSON has; returns
    why it went, or None when it stays (or there is none)."""
    path = out / LIBRARY_JSON
    try:
        library = json.loads(path.read_text())
    except FileNotFoundError:
        return None
    except (OSError, ValueError):
        library = {}
    recorded = library.get("segments") if isinstance(library, dict) else None
    why = None if isinstance(recorded, dict) else "it is of an earlier version"
    for name in sorted(recorded or {}):
        try:
            segments = json.loads((out / f"{name}.json").read_text())["segments"]
        except (OSError, ValueError, KeyError):
            why = f"take {printable(name)} is no longer there"
            break
        if segments != recorded[name]:
            why = f"take {printable(name)} was segmented again, into {len(segments)} segments"
            break
    if why:
        path.unlink(missing_ok=True)
    return why


def write_summary(out: Path, rows: dict[str, dict]) -> None:
    """``summary.csv``: every take of the output folder, this run's rows over the earlier runs'."""
    merged: dict[str, dict] = {}
    try:
        with open(out / SUMMARY_CSV, newline="", encoding="utf-8") as fh:
            merged = {r["take"]: r for r in csv.DictReader(fh)}
    except (OSError, UnicodeDecodeError, csv.Error):
        pass
    merged = {k: r for k, r in merged.items()
              if r.get("status") in ("failed", "interrupted") or (out / f"{k}.json").exists()}  # fmt: skip
    merged.update({printable(k): v for k, v in rows.items()})  # this run's, under names that print
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=CSV_FIELDS, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    writer.writerows(merged[k] for k in sorted(merged))
    atomic_write(out / SUMMARY_CSV, buffer.getvalue())


def run(args: argparse.Namespace, mocapseg) -> int:
    core = importlib.import_module(f"{mocapseg.__name__}.core")
    settings, problem = check(args, core)
    if problem:
        print(f"mocapseg_batch: error: {problem}", file=sys.stderr)
        return USAGE
    version = tomllib.loads((Path(mocapseg.__file__).parent / "blender_manifest.toml").read_text())["version"]
    read = {k: getattr(args, k) for k in READ_OPTIONS}
    output = {k: getattr(args, k) for k in OUTPUT_OPTIONS}
    options = {"settings": settings.to_dict(), "read": read, "output": output, "split": args.split,
               "plots": args.plots, "export": sorted(args.export), "library": args.library}  # fmt: skip
    out = args.out.resolve()
    cores = os.cpu_count() or 1
    if args.jobs > cores:
        print(f"mocapseg_batch: --jobs {args.jobs} on {cores} cores: running {cores} workers", flush=True)
        args.jobs = cores
    takes = find_takes(args.inputs)
    if not takes:
        print("mocapseg_batch: error: no BVH files found in " + ", ".join(map(str, args.inputs)), file=sys.stderr)
        return USAGE
    sweep_partials(out)
    rows: dict[str, dict] = {}
    lock = threading.Lock()
    start = time.perf_counter()
    done = [0]

    def finish(name: str, row: dict) -> None:
        with lock:
            rows[name] = row
            done[0] += 1
            detail = {"failed": f"FAILED: {row['error']}", "interrupted": "stopped before it finished"}.get(
                row["status"], f"{row.get('boundaries', '?')} boundaries")  # fmt: skip
            print(f"[{done[0]}/{len(takes)}] {printable(name)}: {row['status']}, {detail}", flush=True)

    def failed(take: Take, error: str) -> None:
        for path in every_output(take, out):  # an old result of a take that fails now would be stale
            path.unlink(missing_ok=True)
        finish(take.name, {"take": printable(take.name), "status": "failed", "source": printable(str(take.source)),
                           "error": printable(error)})  # fmt: skip

    jobs = []
    for take in takes:
        if take.problem:
            failed(take, take.problem)
            continue
        try:
            take.record = record(Path(take.real))
        except OSError as exc:
            failed(take, _explain(exc))
            continue
        paths = outputs_of(take, out, args)
        for path in set(every_output(take, out)) - files_of(paths):
            path.unlink(missing_ok=True)  # outputs this run no longer asks for
        if not args.force and up_to_date(take, paths, options, version):
            finish(take.name, row_from_summary(take.name, "skipped", json.loads(paths["json"].read_text())))
            continue
        paths["json"].parent.mkdir(parents=True, exist_ok=True)
        jobs.append({"name": take.name, "source": take.real,
                     "input": take.record, "version": version, "options": options, "settings": settings.to_dict(),
                     "read": read, "output": output, "split": args.split, "plots": args.plots,
                     "export": sorted(args.export), "library": args.library,
                     "outputs": {k: str(p) for k, p in paths.items()}})  # fmt: skip
    by_name = {t.name: t for t in takes}

    stop = Stop()

    def report(job: dict, answer: dict) -> None:
        take = by_name[job["name"]]
        if "summary" in answer:
            finish(job["name"], row_from_summary(job["name"], "ok", answer["summary"]))
        elif stop and answer.get("crashed"):  # stopped by the signal, not by its own fault
            remove_partials(take, out)
            finish(take.name, {"take": printable(take.name), "status": "interrupted",
                               "source": printable(str(take.source)), "error": "stopped by a signal"})  # fmt: skip
        else:
            failed(take, answer["error"])

    previous = {sig: signal.signal(sig, stop) for sig in STOPPED}
    try:
        run_jobs(jobs, args, mocapseg.__name__, report, stop)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    write_summary(out, rows)
    if args.library and not stop:
        done_takes = [t.name for t in takes if rows.get(t.name, {}).get("status") in ("ok", "skipped")]
        library = write_library(out, done_takes, core)
        if library:
            path, skeletons = library
            apart = f" ({skeletons} skeletons, each with kinds of its own)" if skeletons > 1 else ""
            print(f"mocapseg_batch: kinds of {len(done_takes)} takes{apart} in {path}", flush=True)
    gone = stale_library(out)
    if gone:
        print(f"mocapseg_batch: removed {out / LIBRARY_JSON}: {gone} (run with --library to make it again)",
              flush=True)  # fmt: skip
    bad = sum(r["status"] == "failed" for r in rows.values())
    seconds = time.perf_counter() - start
    if stop:
        done = sum(r["status"] in ("ok", "skipped") for r in rows.values())  # an interrupted take is not done
        print(f"mocapseg_batch: stopped by {signal.Signals(stop.signal).name}: {done} of {len(takes)} "
              f"takes done in {seconds:.1f} s; summary in {out / SUMMARY_CSV}", flush=True)  # fmt: skip
        return STOPPED[stop.signal]
    print(f"mocapseg_batch: {len(rows) - bad} of {len(rows)} takes done in {seconds:.1f} s; "
          f"summary in {out / SUMMARY_CSV}", flush=True)  # fmt: skip
    return FAILED if bad else OK


def script_arguments(argv: list[str]) -> list[str]:
    """Blender passes its own arguments first; ours follow ``--``."""
    return argv[argv.index("--") + 1 :] if "--" in argv else argv[1:]


def main() -> int:
    try:
        import bpy  # noqa: F401
        import scipy  # noqa: F401
    except ImportError as exc:
        print(
            f"mocapseg_batch: error: {exc.name} is missing. Run inside Blender with the mocapseg extension installed, "
            "or in a Python with the bpy module, scipy and this checkout (see README).",
            file=sys.stderr,
        )
        return USAGE
    try:
        mocapseg = package()
    except ImportError:
        print(
            "mocapseg_batch: error: mocapseg is not installed. In Blender, install the extension zip "
            "(make extension); with the bpy module, run from the dev venv (make test builds it: "
            ".venvs/dev/bin/python -m mocapseg_batch), which holds this checkout as the package mocapseg.",
            file=sys.stderr,
        )
        return USAGE
    core = importlib.import_module(f"{mocapseg.__name__}.core")
    try:
        args = parser(core).parse_args(script_arguments(sys.argv))
    except SystemExit as exc:
        return USAGE if exc.code else OK
    return run(args, mocapseg)


if __name__ == "__main__":
    sys.exit(main())
