"""Time the add-on's Blender path on a 6250-frame action (Blender as a module, the checkout's code).

    .venvs/dev/bin/python bench/blender_speed.py                  # the 6250-frame figures
    .venvs/dev/bin/python bench/blender_speed.py --frames 100000   # one long take: detect, split, memory

A 6250-frame take is written by repeating the motion of CMU 01_01 (31 joints)
and imported with Blender's BVH importer.  Timed, median of 5 runs:
read + detect + write markers (``api.segment`` + ``api.write_markers``), the
read alone with ``foreach_get`` against ``FCurve.evaluate`` per frame, and a
split into 100 primitive actions (``api.split``), and the panel's Granularity and
Minimum Length sliders re-cutting the detection (markers rewritten from the cached levels); then, on
takes of 6,250 and 25,000 frames, the panel's Detect against one Granularity move.
"""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path

import bpy
import numpy as np

from mocapseg import mocapseg_addon
from mocapseg.mocapseg_addon import action_io, api, pose_features

ROOT = Path(__file__).resolve().parents[1]

FRAMES = 6250


def long_take(path: Path, frames: int | None = None) -> None:
    frames = frames or FRAMES
    text = (ROOT / "tests" / "data" / "01_01.bvh").read_text()
    head, _, motion = text.partition("MOTION")
    lines = [line for line in motion.strip().splitlines()[2:] if line.strip()]
    rows = (lines * (frames // len(lines) + 1))[:frames]
    path.write_text(f"{head}MOTION\nFrames: {frames}\nFrame Time: 0.0083333\n" + "\n".join(rows) + "\n")


def slider_figures(frames: int) -> None:
    """The panel's Detect and a Granularity move on a take of ``frames`` frames, the move as a share of Detect."""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "long.bvh"
        long_take(path, frames)
        bpy.ops.wm.read_homefile(use_empty=True)
        t0 = time.perf_counter()
        bpy.ops.import_anim.bvh(filepath=str(path), update_scene_fps=True)
        imported = time.perf_counter() - t0
    scene = bpy.context.scene
    detect = median(bpy.ops.mocapseg.detect_boundaries, 3)
    angles = iter([60.0, 120.0] * 50)

    def slide() -> None:
        scene.mocapseg.merge_angle = next(angles)

    move = median(slide, 21)
    assert not bpy.context.window_manager.mocapseg_result.note  # every move re-cut
    print(f"{frames} frames: import {imported:.2f} s, Detect (operator) {detect:.3f} s, a Granularity move "
          f"{move * 1e3:.1f} ms = {move / detect:.3f} x Detect")  # fmt: skip


def median(fn, repeats: int = 5) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def long_take_run(frames: int) -> None:
    """Detect and split once on a take of ``frames`` frames (the long-take figures), with peak memory."""
    import resource

    scene = bpy.context.scene
    obj = bpy.context.view_layer.objects.active
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    t0 = time.perf_counter()
    seg = api.segment(obj, scene=scene)
    api.write_markers(scene, seg, obj=obj)
    t1 = time.perf_counter()
    made = api.split(obj, seg)
    t2 = time.perf_counter()
    after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    stages = ", ".join(f"{k} {v:.2f} s" for k, v in seg.timings.items())
    print(f"{frames} frames, Blender {bpy.app.version_string}: detect + markers {t1 - t0:.2f} s ({stages}); "
          f"split into {len(made)} actions {t2 - t1:.2f} s; peak memory {before:.0f} -> {after:.0f} MiB")  # fmt: skip


def main() -> None:
    import argparse

    global FRAMES
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=FRAMES, help="take length; other than 6250: one long-take run")
    FRAMES = ap.parse_args().frames
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "long.bvh"
        long_take(path)
        bpy.ops.wm.read_homefile(use_empty=True)
        bpy.ops.import_anim.bvh(filepath=str(path), update_scene_fps=True)
    if FRAMES != 6250:
        long_take_run(FRAMES)
        return
    scene = bpy.context.scene
    obj = bpy.context.view_layer.objects.active
    curves = action_io.assigned_fcurves(obj)
    first, last = action_io.frame_range(obj.animation_data.action)
    frames = np.arange(first, last + 1)

    def detect():
        api.write_markers(scene, api.segment(obj, scene=scene))

    def read_fast():
        pose_features.read(obj)

    def read_evaluate():
        for fc in curves:
            np.fromiter((fc.evaluate(f) for f in frames.tolist()), dtype=np.float64, count=len(frames))

    seg = api.segment(obj, scene=scene)
    cuts = np.linspace(frames[0], frames[-1], 101)[1:-1].round().astype(int).tolist()

    def split():
        made = api.split(obj, cuts)
        for action in made:
            bpy.data.actions.remove(action)

    print(f"{len(frames)} frames x {len(curves)} F-curves, Blender {bpy.app.version_string}")
    print(f"read + detect + markers: {median(detect):.3f} s  ({seg.boundaries.size} boundaries, k = {seg.components})")
    fast, slow = median(read_fast), median(read_evaluate, 3)
    print(f"  of which read (foreach_get): {fast:.3f} s; the same curves with FCurve.evaluate: {slow:.3f} s")
    print("  engine stages: " + ", ".join(f"{k} {v * 1e3:.0f} ms" for k, v in seg.timings.items()))
    print(f"split into {len(cuts) + 1} actions: {median(split, 3):.3f} s")
    plain = median(lambda: api.segment(obj, scene=scene).timings)
    timed = [api.segment(obj, scene=scene).timings for _ in range(5)]
    kinds = sorted(t["kinds"] for t in timed)[2]
    total = sorted(t["total"] for t in timed)[2]
    switch = median(lambda: seg.at(level="repetition"), 21)
    print(f"kinds and repetitions: {kinds * 1e3:.1f} ms of Detect's {total * 1e3:.0f} ms "
          f"({kinds / (total - kinds):.0%} of the rest of Detect; the whole Detect call {plain:.3f} s); "
          f"the level switch from the cache {switch * 1e3:.1f} ms")  # fmt: skip

    mocapseg_addon.register()  # the panel's settings, whose Granularity and Minimum Length re-cut at once
    bpy.ops.mocapseg.detect_boundaries()
    angles = iter([60.0, 120.0] * 50)
    lengths = iter([0.3, 0.0] * 50)

    def slide_angle():
        scene.mocapseg.merge_angle = next(angles)

    def slide_length():
        scene.mocapseg.min_length = next(lengths)

    print(
        f"slider (markers re-cut from the cached levels): Granularity {median(slide_angle, 21) * 1e3:.1f} ms, "
        f"Minimum Length {median(slide_length, 21) * 1e3:.1f} ms"
    )
    for frames in (6250, 25000):  # a move against Detect of the same take, in the same run
        slider_figures(frames)


if __name__ == "__main__":
    main()
