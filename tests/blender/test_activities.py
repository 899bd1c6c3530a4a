"""Cut At: Activities in a real (headless) Blender, on a real take of jumps and a turn imported with Blender's
importer."""

from __future__ import annotations

import bpy
from test_extension import reference_features, scene_fps

from blender_helpers import count_reads, import_bvh, key_snapshot, markers
from testdata import DATA


def test_cut_at_activities_marks_and_splits_each_activity_from_the_cache_and_leaves_the_take(
    ext, fresh, monkeypatch
) -> None:
    obj = import_bvh("01_01.bvh")
    keys = key_snapshot(obj)
    features, first = reference_features(ext, obj)
    reads = count_reads(ext, monkeypatch)
    assert bpy.ops.mocapseg.detect_boundaries() == {"FINISHED"}
    fresh.mocapseg.level = "activity"
    assert len(reads) == 1  # the switch read no F-curve
    want = ext.core.segment(features, scene_fps(fresh), level="activity")
    assert want.boundaries.size >= 2  # runs of jumps, the turns between them
    got = sorted(markers(fresh), key=lambda m: m[1])
    assert [f for _, f in got] == (want.boundaries + first).tolist()
    assert [n for n, _ in got] == [f"prim_{i:03d}_k{k}" for i, k in enumerate(want.kinds[1:].tolist(), start=2)]
    result = bpy.context.window_manager.mocapseg_result
    assert result.level == "activity" and len(result.primitives) == len(want.segments)
    made = ext.mocapseg_addon.api.split(obj, want)
    assert len(made) == len(want.segments)
    assert key_snapshot(obj).keys() == keys.keys()
    assert all((key_snapshot(obj)[k] == v).all() for k, v in keys.items())


def cropped(text: str, start: int) -> str:
    """A BVH file's text with its motion from frame ``start`` (0-based) on: the take's later part alone."""
    lines = text.splitlines()
    motion = next(i for i, line in enumerate(lines) if line.strip() == "MOTION")
    rows = [line for line in lines[motion + 3 :] if line.strip()][start:]
    return "\n".join([*lines[: motion + 1], f"Frames: {len(rows)}", lines[motion + 2], *rows]) + "\n"


def test_group_takes_at_the_activity_level_names_one_movement_alike_in_both_takes(ext, fresh, tmp_path) -> None:
    whole = import_bvh("01_01.bvh")
    alone = ext.core.segment(reference_features(ext, whole)[0], scene_fps(fresh), level="activity")
    start = int(alone.boundaries[-2]) + 1  # the take from its last activity but one on, a file of its own
    later = tmp_path / "01_01_later.bvh"
    later.write_text(cropped((DATA / "01_01.bvh").read_text(), start))
    part = import_bvh(str(later))
    for obj in (whole, part):
        obj.select_set(True)
    fresh.mocapseg.level = "activity"
    assert bpy.ops.mocapseg.group_takes() == {"FINISHED"}
    records = fresh["mocapseg_marker_records"]
    kinds = [[r["name"].rsplit("_k", 1)[1] for r in sorted(records, key=lambda r: r["frame"]) if r["armature"] == o]
             for o in (whole, part)]  # fmt: skip
    # the part's activities are the whole take's last two, and named as they are there
    assert kinds[1] == kinds[0][-len(kinds[1]) :]
