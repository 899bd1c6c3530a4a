"""One batch worker: a long-lived Blender that segments the takes the parent (``mocapseg_batch.py``) sends it.

    blender --background --python mocapseg_batch_worker.py -- PACKAGE   (started by the parent, never by hand)

Jobs arrive as JSON lines on standard input; each answer is one line
``@@mocapseg-result {...}`` on standard output (Blender prints its own lines
there too).  Every take starts from factory settings, and every file it
writes goes to a temporary name first and is renamed into place, so an
interrupted take never leaves a half-written output behind.
"""

from __future__ import annotations

import importlib
import json
import math
import os
import re
import signal
import sys
import time
import traceback
from pathlib import Path

RESULT = "@@mocapseg-result "
READY = "@@mocapseg-ready"
#: frame rates a take's rate is rounded to when within 0.01 % (the BVH importer gives 120.00048 for 1/120 s)
COMMON_RATES = (10, 12, 15, 23.976, 24, 25, 29.97, 30, 48, 50, 59.94, 60, 72, 90, 100, 120, 144, 180, 240, 250,
                300, 360, 480, 500, 960, 1000)  # fmt: skip
#: a test hook: a take whose name contains this is answered by the worker killing itself (a real crash)
CRASH_ON = os.environ.get("MOCAPSEG_BATCH_TEST_CRASH", "")


class TakeError(Exception):
    """A problem with one take, worded for the summary."""


def common_rate(fps: float) -> float:
    """``fps`` rounded to the nearest common rate when within 0.01 % of it."""
    nearest = min(COMMON_RATES, key=lambda r: abs(r - fps))
    return float(nearest) if abs(nearest - fps) <= 1e-4 * nearest else fps


def bvh_header(path: Path) -> tuple[int, float]:
    """Frames and frame time from a BVH file's MOTION section, or a TakeError saying what is wrong with it."""
    text = path.read_bytes().decode("utf-8", errors="replace")
    if not text.strip():
        raise TakeError("the file is empty")
    if not text.lstrip().startswith("HIERARCHY"):
        raise TakeError("not a BVH file (it does not start with HIERARCHY)")
    if "MOTION" not in text:
        raise TakeError("no MOTION section: the file is truncated or not a BVH file")
    motion = text.split("MOTION", 1)[1].splitlines()
    try:
        frames = int(next(line for line in motion if line.strip().startswith("Frames:")).split(":")[1])
        frame_time = float(next(line for line in motion if line.strip().startswith("Frame Time:")).split(":")[1])
    except (StopIteration, ValueError, IndexError):
        raise TakeError("the MOTION header has no readable 'Frames:' and 'Frame Time:' lines") from None
    if not math.isfinite(frame_time) or frame_time <= 0:
        raise TakeError(f"Frame Time {frame_time:g} is not a positive number of seconds")
    if frames < 3:
        raise TakeError(f"{frames} frames; at least 3 are needed")
    rows = [line for line in motion[motion.index(next(m for m in motion if "Frame Time:" in m)) + 1 :] if line.strip()]
    if len(rows) < frames:
        raise TakeError(f"truncated: the header promises {frames} frames, the file holds {len(rows)}")
    check_finite(text)
    return frames, frame_time


NOT_FINITE = re.compile(r"nan|inf", re.IGNORECASE)


def channels(text: str) -> list[str]:
    """Each motion column's joint and channel (``LeftUpLeg Zrotation``), from the HIERARCHY section."""
    names, joint = [], ""
    for line in text.split("MOTION", 1)[0].splitlines():
        words = line.split()
        if words[:1] in (["ROOT"], ["JOINT"]) and len(words) > 1:
            joint = words[1]
        elif words[:1] == ["CHANNELS"]:
            names.extend(f"{joint} {channel}" for channel in words[2:])
    return names


def check_finite(text: str) -> None:
    """A TakeError naming the first value of the motion that is not a finite number (``nan``, ``inf``), by its
    line and channel: Blender's importer would put that bone at its rest pose for the frame without a word."""
    start = text.index("MOTION")
    if not NOT_FINITE.search(text, start):  # the common case: one scan, no parsing
        return
    names = channels(text)
    first_line = text.count("\n", 0, start) + 1
    for number, line in enumerate(text[start:].splitlines(), start=first_line):
        if not NOT_FINITE.search(line) or "Frame" in line:
            continue
        for column, word in enumerate(line.split()):
            try:
                finite = math.isfinite(float(word))
            except ValueError:
                continue
            if not finite:
                channel = names[column] if column < len(names) else f"column {column + 1}"
                raise TakeError(f"line {number}: {channel} is {word}, not a number: fix or remove that frame "
                                "(Blender's importer would put the bone at its rest pose there)")  # fmt: skip


def importer_error(exc: BaseException) -> str:
    """The importer's own complaint, without Blender's traceback and internal file locations."""
    lines = [line.strip() for line in str(exc).splitlines() if line.strip()]
    lines = [line for line in lines if not line.startswith(("Location:", "Traceback", "File ", "Error: Python:"))]
    return lines[-1] if lines else exc.__class__.__name__


def replace_into(tmp: Path, final: Path) -> None:
    final.parent.mkdir(parents=True, exist_ok=True)
    os.replace(tmp, final)


def temporary(final: Path) -> Path:
    """A name beside ``final`` for writing it first (same suffix, so exporters keep it)."""
    return final.with_name(f".{final.stem}.partial-{os.getpid()}{final.suffix}")


def take(job: dict, mocapseg) -> dict:
    """Segment one take and write its outputs; returns its summary (written as its JSON last)."""
    import bpy

    api = importlib.import_module(f"{mocapseg.__name__}.mocapseg_addon.api")
    core = importlib.import_module(f"{mocapseg.__name__}.core")
    t0 = time.perf_counter()
    source = Path(os.fsdecode(job["source"]))
    outputs = {kind: Path(path) for kind, path in job["outputs"].items()}
    output = job["output"]
    bvh_header(source)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    try:
        result = bpy.ops.import_anim.bvh(filepath=str(source), update_scene_fps=True, update_scene_duration=True)
    except Exception as exc:  # the importer raises whatever its parser hit
        raise TakeError(f"Blender's BVH importer failed: {importer_error(exc)}") from None
    if result != {"FINISHED"}:
        raise TakeError("Blender's BVH importer gave up")
    scene = bpy.context.scene
    obj = bpy.context.view_layer.objects.active
    rate = job["read"]["fps"] or common_rate(api.scene_fps(scene))
    scene.render.fps = max(1, round(rate))
    scene.render.fps_base = scene.render.fps / rate  # exactly 1 for a whole rate
    reading = {k: v for k, v in job["read"].items() if k != "fps"}
    try:
        seg = api.segment(obj, core.Settings(**job["settings"]), fps=rate, scene=scene, **reading)
    except api.ActionError as exc:
        raise TakeError(str(exc)) from None
    if job.get("library"):  # each feature column's bone and channel, read before Split can change the action
        pose_features = importlib.import_module(f"{mocapseg.__name__}.mocapseg_addon.pose_features")
        columns = pose_features.columns(obj, representation=seg.settings.representation, **reading)
    api.write_markers(scene, seg, output["marker_prefix"])
    made = []
    if job["split"]:
        made = api.split(obj, seg, name_template=output["name_template"], start_at_one=output["start_at_one"],
                         nla=output["nla"])  # fmt: skip
    tmp = temporary(outputs["blend"])
    bpy.ops.wm.save_as_mainfile(filepath=str(tmp), copy=True)
    replace_into(tmp, outputs["blend"])
    exported = export(job, obj, outputs) if job["export"] else {}
    summary = {
        "source": os.fsdecode(job["source"]),
        "input": job["input"],
        "version": job["version"],
        "options": job["options"],
        "fps": rate,
        "frames": seg.frames,
        "frame_range": [seg.first_frame, seg.first_frame + seg.frames - 1],
        "parameters": {**seg.settings.to_dict(), "merge_angle": seg.settings.angle, **job["read"], **output},
        "cutoff_used": seg.cutoff_hz,
        "boundaries": {
            "frames": seg.boundary_frames.tolist(),
            "seconds": [b / rate for b in seg.boundaries.tolist()],
            "strengths": [round(s, 3) for s in seg.strengths.tolist()],
        },
        "segments": [list(s) for s in seg.segment_frames],
        "level": seg.level,
        "kinds": seg.kinds.tolist(),
        "repetitions": seg.repetitions.tolist(),
        "bouts": seg.bouts.tolist(),
        "loops": seg.loops.tolist(),
        "repetition_count": seg.repetition_count,
        "loop_count": seg.loop_count,
        "components": seg.components,
        "explained_variance": seg.explained_variance,
        "actions": [a.name for a in made],
        "outputs": {kind: str(path) for kind, path in outputs.items()},
        "exports": exported,
        "timings": {**seg.timings, "take": time.perf_counter() - t0},
    }
    if job.get("library"):  # what the parent groups every take of the run by (core.grouping.group_paths)
        scatter, basis, paths, centre = core.grouping.part(seg)
        summary["library"] = {
            "scatter": scatter.tolist(), "basis": basis.tolist(), "paths": paths.tolist(),
            "variance": seg.settings.variance, "centre": centre.tolist(),
            "columns": [list(c) for c in columns],  # each feature column's bone and channel: its skeleton
        }  # fmt: skip
        if seg.level == "activity":  # what activities are grouped by: their poses, as Group Takes groups them
            summary["library"]["poses"] = [p.tolist() for p in core.activities.sampled(list(seg.activities.poses))]
    if job["plots"]:
        try:
            plot = importlib.import_module(f"{mocapseg.__name__}.dev.plot")
        except ImportError as exc:
            raise TakeError(f"--plots needs the checkout's dev tools and matplotlib ({exc})") from None
        tmp = temporary(outputs["png"])
        plot.draw_take(seg, tmp, title=source.name, prefix=output["marker_prefix"])
        replace_into(tmp, outputs["png"])
    tmp = temporary(outputs["json"])
    tmp.write_text(json.dumps(summary, indent=2, allow_nan=False))
    replace_into(tmp, outputs["json"])
    return summary


def export(job: dict, obj, outputs: dict[str, Path]) -> dict[str, list[str]]:
    """One file per take with one clip per primitive action, through Blender's own exporters.

    The .blend is already saved: the source action is removed here so that
    only the primitives become clips.
    """
    import bpy

    source = obj.animation_data.action
    obj.animation_data.action = None
    for track in list(obj.animation_data.nla_tracks):
        obj.animation_data.nla_tracks.remove(track)
    bpy.data.actions.remove(source)
    clips = sorted(a.name for a in bpy.data.actions)
    written = {}
    for kind in job["export"]:
        final = outputs[kind]
        tmp = temporary(final)
        if kind == "gltf":
            # a .gltf (JSON) with its buffer beside it, both renamed into place
            bpy.ops.export_scene.gltf(filepath=str(tmp), export_format="GLTF_SEPARATE", export_animation_mode="ACTIONS")
            data = json.loads(tmp.read_text())
            bin_tmp = tmp.with_suffix(".bin")
            data["buffers"][0]["uri"] = final.with_suffix(".bin").name
            replace_into(bin_tmp, final.with_suffix(".bin"))
            tmp.write_text(json.dumps(data))
        else:
            bpy.ops.export_scene.fbx(filepath=str(tmp), bake_anim_use_all_actions=True, bake_anim_use_nla_strips=False,
                                     add_leaf_bones=False)  # fmt: skip
        replace_into(tmp, final)
        written[kind] = clips
    return written


def serve(package: str) -> int:
    """Answer jobs from standard input until it closes, with the mocapseg package the parent named."""
    # Ctrl-C reaches the whole process group: the parent decides, stopping the workers it must
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    import bpy  # noqa: F401  (Blender first: the installed extension is importable only then)

    mocapseg = importlib.import_module(package)
    print(READY, flush=True)  # the parent's timeout for each take starts from here
    for line in sys.stdin:
        if not line.strip():
            continue
        job = json.loads(line)
        if CRASH_ON and CRASH_ON in job["name"]:
            os.kill(os.getpid(), signal.SIGKILL)
        answer = {"name": job["name"]}
        try:
            answer["summary"] = take(job, mocapseg)
        except TakeError as exc:
            answer["error"] = str(exc)
        except OSError as exc:
            answer["error"] = f"{exc.strerror or exc} ({exc.filename})" if exc.filename else str(exc)
        except Exception as exc:  # a bug must cost one take, not the worker
            answer["error"] = f"{exc.__class__.__name__}: {exc}"
            traceback.print_exc()
        for final in job["outputs"].values():  # nothing half-written stays behind a failed take
            for leftover in (temporary(Path(final)), temporary(Path(final)).with_suffix(".bin")):
                leftover.unlink(missing_ok=True)
        print(RESULT + json.dumps(answer), flush=True)
    return 0


if __name__ == "__main__":
    arguments = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else sys.argv[1:]
    sys.exit(serve(arguments[0]))
