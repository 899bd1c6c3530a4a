"""Kinds, repetitions and loops in a real (headless) Blender, on a real walk imported with Blender's importer."""

from __future__ import annotations

import re

import bpy
import numpy as np
import pytest
from test_extension import reference_features, scene_fps

from blender_helpers import count_reads, import_bvh, markers, select_owner
from testdata import DATA, with_legs_swapped


def test_cut_at_repetitions_comes_from_the_cache_and_names_kinds_and_repetitions(ext, fresh, monkeypatch) -> None:
    obj = import_bvh("12_01.bvh")
    features, first = reference_features(ext, obj)
    reads = count_reads(ext, monkeypatch)
    assert bpy.ops.mocapseg.detect_boundaries() == {"FINISHED"}
    prims = ext.core.segment(features, scene_fps(fresh))
    names = [n for n, _ in sorted(markers(fresh), key=lambda m: m[1])]
    assert names == [f"prim_{i:03d}_k{k}" for i, k in enumerate(prims.kinds[1:].tolist(), start=1)]
    fresh.mocapseg.level = "repetition"
    assert len(reads) == 1  # the level switch read no F-curve
    want = prims.at(level="repetition")
    assert want.repetitions.max() >= 2  # the walk's gait cycles
    got = sorted(markers(fresh), key=lambda m: m[1])
    assert [f for _, f in got] == (want.boundaries + first).tolist()
    numbered = [n for n, _ in got if re.search(r"_r\d+$", n)]
    assert len(numbered) == int((want.repetitions[1:] > 0).sum())
    result = bpy.context.window_manager.mocapseg_result
    assert result.level == "repetition" and result.repetitions == int((want.repetitions > 0).sum())
    assert [p.repetition for p in result.primitives] == want.repetitions.tolist()
    # clicking a kind selects its markers and no others
    kind = int(want.kinds[1])
    bpy.ops.mocapseg.select_kind(kind=kind)
    chosen = {m.frame for m in fresh.timeline_markers if m.select}
    assert chosen == {p.start for p in result.primitives if p.kind == kind and p.index > 1}
    fresh.mocapseg.level = "primitive"
    assert sorted(f for _, f in markers(fresh)) == (prims.boundaries + first).tolist() and len(reads) == 1


def test_a_loop_splits_into_a_cyclic_action_that_is_the_source_and_does_not_jump_where_it_wraps(ext, fresh) -> None:
    obj = import_bvh("12_01.bvh")
    source = obj.animation_data.action
    features, first = reference_features(ext, obj)
    seg = ext.mocapseg_addon.api.segment(obj, level="repetition")
    assert seg.loops.any()
    made = ext.mocapseg_addon.api.split(obj, seg)
    assert len(made) == len(seg.segments)
    assert all(f"_k{k}" in a.name for a, k in zip(made, seg.kinds.tolist(), strict=True))
    curves = {(fc.data_path, fc.array_index): fc for fc in ext.mocapseg_addon.action_io.all_fcurves(source)}
    for action, (a, b), loop in zip(made, seg.segment_frames, seg.loops.tolist(), strict=True):
        assert action.use_cyclic == loop and action.use_frame_range == loop
        if not loop:
            continue
        assert (round(action.frame_start), round(action.frame_end)) == (a, b)
        for fc in ext.mocapseg_addon.action_io.all_fcurves(action):
            want = curves[(fc.data_path, fc.array_index)]
            assert all(abs(fc.evaluate(f) - want.evaluate(f)) < 1e-5 for f in range(a, b + 1))
        # played as a cycle, the pose where it wraps (its last frame is its first again) moves no more than
        # LOOP_STEPS frames of its own motion do, in the filtered poses the take was segmented on
        rows = seg.trajectory[a - first : b - first + 1]
        step = np.linalg.norm(np.diff(rows, axis=0), axis=1).mean()
        assert np.linalg.norm(rows[-1] - rows[0]) <= ext.core.repetitions.LOOP_STEPS * step
        # and on the raw rotations it is within a few of them (a real walk's cycles never close exactly)
        raw = features[a - first : b - first + 1]
        assert np.linalg.norm(raw[-1] - raw[0]) <= 8 * np.linalg.norm(np.diff(raw, axis=0), axis=1).mean()


def test_group_takes_gives_one_skeleton_one_set_of_kinds_and_refuses_another(ext, fresh, tmp_path) -> None:
    first = import_bvh("12_01.bvh")
    second = import_bvh("12_01.bvh")  # the same walk imported again: another armature, another action
    # and once more from a file listing the right leg before the left: the same bones, made in another order
    swapped = tmp_path / "12_01_swapped.bvh"
    swapped.write_text(with_legs_swapped((DATA / "12_01.bvh").read_text()))
    third = import_bvh(str(swapped))
    assert [b.name for b in third.data.bones][1:3] == ["RHipJoint", "RightUpLeg"]
    for obj in (first, second, third):
        obj.select_set(True)
    assert bpy.ops.mocapseg.group_takes() == {"FINISHED"}
    records = fresh["mocapseg_marker_records"]
    assert {r["armature"].name for r in records} == {first.name, second.name, third.name}
    names = [sorted((r["frame"], r["name"]) for r in records if r["armature"] == o) for o in (first, second, third)]
    assert names[0] == names[1] == names[2] and all(re.fullmatch(r"prim_\d{3}_k\d+", n) for _, n in names[0])
    alone = ext.core.segment(reference_features(ext, first)[0], scene_fps(fresh))
    assert len(names[0]) == alone.boundaries.size
    # another skeleton cannot share the kinds: refused, and the markers stay as they were; as many columns
    # do not make one skeleton (CMU 01_01 names two finger bones otherwise)
    before = markers(fresh)
    for name, bones in (("01_01.bvh", ["LeftHandIndex1", "LFingers"]), ("10_01.bvh", ["hip"])):
        other = import_bvh(name)
        for obj in (first, second, other):
            obj.select_set(True)
        with pytest.raises(RuntimeError, match="cannot be grouped") as refused:
            bpy.ops.mocapseg.group_takes()
        assert all(f"'{bone}'" in str(refused.value) for bone in bones), str(refused.value)
        assert markers(fresh) == before
        bpy.data.objects.remove(other)
    # what the message offers: reading only the bones the two share groups them
    other = import_bvh("01_01.bvh")
    for obj in bpy.context.selected_objects:
        obj.select_set(False)
    shared = {pb.name for pb in first.pose.bones} & {pb.name for pb in other.pose.bones}
    for obj in (first, other):
        for pb in obj.pose.bones:
            select_owner(pb).select = pb.name in shared
        obj.select_set(True)
    fresh.mocapseg.bones = "SELECTED"
    assert bpy.ops.mocapseg.group_takes() == {"FINISHED"}
    assert {r["armature"].name for r in fresh["mocapseg_marker_records"]} >= {first.name, other.name}
