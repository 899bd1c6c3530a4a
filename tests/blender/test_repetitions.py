"""Kinds, repetitions and loops in a real (headless) Blender, on a real walk imported with Blender's importer."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import bpy
import numpy as np
import pytest
from test_extension import reference_features, reference_heading, scene_fps

from blender_helpers import count_reads, import_bvh, key_snapshot, markers, select_owner
from testdata import DATA, with_a_turned_copy, with_legs_swapped


def test_cut_at_repetitions_comes_from_the_cache_and_names_kinds_and_repetitions(ext, fresh, monkeypatch) -> None:
    obj = import_bvh("12_01.bvh")
    features, first = reference_features(ext, obj)
    reads = count_reads(ext, monkeypatch)
    assert bpy.ops.mocapseg.detect_boundaries() == {"FINISHED"}
    prims = ext.core.segment(features, scene_fps(fresh), heading=reference_heading(obj))
    names = [n for n, _ in sorted(markers(fresh), key=lambda m: m[1])]
    assert names == [f"prim_{i:03d}_k{k}" for i, k in enumerate(prims.kinds[1:].tolist(), start=2)]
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
    made = ext.mocapseg_addon.api.split(obj, seg, in_place=False)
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
        # LOOP_S seconds of its own motion do, in the filtered poses the take was segmented on
        rows = seg.trajectory[a - first : b - first + 1]
        step = np.linalg.norm(np.diff(rows, axis=0), axis=1).mean()
        assert np.linalg.norm(rows[-1] - rows[0]) <= ext.core.repetitions.LOOP_S * seg.fps * step
        # and on the raw rotations it is within a few of them (a real walk's cycles never close exactly)
        raw = features[a - first : b - first + 1]
        assert np.linalg.norm(raw[-1] - raw[0]) <= 8 * np.linalg.norm(np.diff(raw, axis=0), axis=1).mean()


def test_an_in_place_walk_loop_repeats_on_the_spot_with_no_jump_where_it_wraps(ext, fresh) -> None:
    obj = import_bvh("12_01.bvh")
    source = obj.animation_data.action
    before = key_snapshot(obj)
    seg = ext.mocapseg_addon.api.segment(obj, level="repetition")
    io = ext.mocapseg_addon.action_io
    made = ext.mocapseg_addon.api.split(obj, seg)  # In Place is the default
    after = key_snapshot(obj)
    assert after.keys() == before.keys() and all(np.array_equal(after[k], before[k]) for k in before)  # its travel
    root = next(b.name for b in obj.data.bones if b.parent is None)
    curves = {(fc.data_path, fc.array_index): fc for fc in io.all_fcurves(source)}
    loops = [(action, span) for action, span, loop in zip(made, seg.segment_frames, seg.loops.tolist(), strict=True)
             if loop]  # fmt: skip
    assert loops
    for action, (a, b) in loops:
        located = [fc for fc in io.all_fcurves(action) if fc.data_path == f'pose.bones["{root}"].location']
        assert len(located) == 3
        travel = [curves[(fc.data_path, fc.array_index)].evaluate(b) - curves[(fc.data_path, fc.array_index)]
                  .evaluate(a) for fc in located]  # fmt: skip
        assert max(abs(t) for t in travel) > 1.0  # the walk goes forwards over a cycle ...
        for fc in located:
            values = np.array([fc.evaluate(f) for f in range(a, b + 1)])
            steps = np.abs(np.diff(values))
            # ... and the loop does not: played as a cycle, its last frame is its first again, with no jump
            assert abs(values[-1] - values[0]) <= max(steps.max(), 1e-4)
        for fc in io.all_fcurves(action):  # every other curve is the source's
            if fc.data_path != f'pose.bones["{root}"].location':
                want = curves[(fc.data_path, fc.array_index)]
                assert all(abs(fc.evaluate(f) - want.evaluate(f)) < 1e-5 for f in range(a, b + 1, 7))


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


def test_split_cuts_each_take_at_the_level_asked_whatever_level_its_markers_were_made_at(ext, fresh) -> None:
    """Two takes detected at Primitives; Cut At moved to Repetitions with A active re-cuts A only; splitting B
    then cuts B at Repetitions too, and B's markers and the panel's list say so."""
    a, b = import_bvh("12_01.bvh"), import_bvh("12_01.bvh")
    for obj in (a, b):
        bpy.context.view_layer.objects.active = obj
        assert bpy.ops.mocapseg.detect_boundaries() == {"FINISHED"}
    bpy.context.view_layer.objects.active = a
    fresh.mocapseg.level = "repetition"
    want = ext.mocapseg_addon.api.segment(b, level="repetition")
    assert want.boundaries.size < ext.mocapseg_addon.api.segment(b).boundaries.size
    bpy.context.view_layer.objects.active = b
    assert bpy.ops.mocapseg.split_action() == {"FINISHED"}
    made = ext.mocapseg_addon.split.made_from(b.animation_data.action)
    assert len(made) == len(want.segments)
    mine = sorted(r["frame"] for r in fresh["mocapseg_marker_records"] if r["armature"] == b)
    assert mine == want.boundary_frames.tolist()
    assert {r["level"] for r in fresh["mocapseg_marker_records"] if r["armature"] == b} == {"repetition"}
    result = bpy.context.window_manager.mocapseg_result
    assert (result.armature, result.level, len(result.primitives)) == (b.name, "repetition", len(want.segments))
    # asked by the operator itself, the other way round
    assert bpy.ops.mocapseg.split_action(level="primitive") == {"FINISHED"}
    assert len(ext.mocapseg_addon.split.made_from(b.animation_data.action)) == len(want.at(level="primitive").segments)


def test_markers_edited_at_another_level_than_asked_are_refused_and_nothing_changes(ext, fresh) -> None:
    obj = import_bvh("12_01.bvh")
    assert bpy.ops.mocapseg.detect_boundaries() == {"FINISHED"}
    fresh.timeline_markers.new("prim_extra", frame=sorted(m.frame for m in fresh.timeline_markers)[0] + 3)
    before = markers(fresh)
    with pytest.raises(RuntimeError, match=r"are cuts at Primitives.*asked for Repetitions"):
        bpy.ops.mocapseg.split_action(level="repetition")
    assert markers(fresh) == before
    assert ext.mocapseg_addon.split.made_from(obj.animation_data.action) == []


def test_a_marker_of_the_users_keeps_the_kinds_and_loops_of_the_pieces_it_leaves_whole(ext, fresh) -> None:
    obj = import_bvh("12_01.bvh")
    fresh.mocapseg.level = "repetition"
    assert bpy.ops.mocapseg.detect_boundaries() == {"FINISHED"}
    seg = ext.mocapseg_addon.api.segment(obj, level="repetition")
    loops = [i for i, loop in enumerate(seg.loops.tolist()) if loop]
    assert len(loops) >= 2
    a, b = seg.segment_frames[loops[0]]
    fresh.timeline_markers.new("prim_mine", frame=(a + b) // 2)  # the user's cut inside the first loop
    assert bpy.ops.mocapseg.split_action() == {"FINISHED"}
    made = sorted(ext.mocapseg_addon.split.made_from(obj.animation_data.action), key=lambda x: x.frame_range[0])
    assert len(made) == len(seg.segments) + 1
    spans = {(round(x.frame_range[0]), round(x.frame_range[1])): x for x in made}
    for i, ((s, e), kind, loop) in enumerate(zip(seg.segment_frames, seg.kinds.tolist(), seg.loops.tolist())):
        if i == loops[0]:
            continue
        piece = spans[(s, e)]
        assert piece.name.endswith(f"_k{kind}") and piece.use_cyclic == loop
    halves = [spans[(a, (a + b) // 2)], spans[((a + b) // 2, b)]]
    assert all(h.name.endswith(f"_k{seg.kinds[loops[0]]}") and not h.use_cyclic for h in halves)


def clips_read_back(path, importer) -> list[str]:
    """The actions Blender's own importer makes of an exported file, in an empty scene."""
    bpy.ops.wm.read_homefile(use_empty=True)
    importer(filepath=str(path))
    return sorted(a.name for a in bpy.data.actions)


def test_after_split_with_nla_strips_the_exports_the_readme_names_give_one_clip_per_piece(ext, fresh, tmp_path):
    """The quick start's export step as written: FBX with *All Actions* unticked gives one clip per piece; glTF's
    defaults give every piece and the source too (as the README says), the source action staying as it was."""
    obj = import_bvh("12_01.bvh")
    keys = key_snapshot(obj)
    fresh.mocapseg.level = "repetition"
    assert bpy.ops.mocapseg.detect_boundaries() == {"FINISHED"}
    assert bpy.ops.mocapseg.split_action(nla=True) == {"FINISHED"}
    pieces = sorted(a.name for a in ext.mocapseg_addon.split.made_from(obj.animation_data.action))
    source = obj.animation_data.action.name
    assert len(pieces) >= 3
    assert bpy.ops.export_scene.fbx(filepath=str(tmp_path / "take.fbx"), bake_anim_use_all_actions=False)
    # glTF from the file as saved, in a Blender of its own that leaves without Blender's exit: after a glTF
    # export the bpy module of 4.5 never exits (run in this process, beside the other tests) and that of 4.2
    # crashes on exit, the file written
    assert bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "take.blend"), copy=True) == {"FINISHED"}
    export = (f"import bpy, os; bpy.ops.wm.open_mainfile(filepath={str(tmp_path / 'take.blend')!r}); "
              f"bpy.ops.export_scene.gltf(filepath={str(tmp_path / 'take.gltf')!r}, export_format='GLTF_SEPARATE'); "
              "os._exit(0)")
    proc = subprocess.run([sys.executable, "-c", export], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert key_snapshot(obj).keys() == keys.keys() and all((key_snapshot(obj)[k] == v).all() for k, v in keys.items())
    fbx = clips_read_back(tmp_path / "take.fbx", bpy.ops.import_scene.fbx)
    assert len(fbx) == len(pieces) and all(any(p in name for p in pieces) for name in fbx), fbx
    gltf = sorted(a["name"] for a in json.loads((tmp_path / "take.gltf").read_text())["animations"])
    whole = [name for name in gltf if not any(p in name for p in pieces)]
    assert len(gltf) == len(pieces) + 1 and len(whole) == 1 and whole[0].startswith(source), gltf


def test_a_walk_read_with_its_root_location_keeps_about_its_cuts(ext, fresh) -> None:
    """*Root Location* adds the root's travel without swamping the rotations: 12_01, a walk that travels
    about three body lengths, gets about as many boundaries with it as without (it used to get none)."""
    obj = import_bvh("12_01.bvh")
    api = ext.mocapseg_addon.api
    alone = api.segment(obj).boundaries.size
    travelled = api.segment(obj, include_root_location=True)
    assert alone > 5 and abs(travelled.boundaries.size - alone) <= 0.2 * alone
    assert bpy.ops.mocapseg.detect_boundaries(include_root_location=True) == {"FINISHED"}
    assert len(fresh.timeline_markers) == travelled.boundaries.size


def test_a_granularity_that_cuts_other_primitives_after_group_takes_says_the_kinds_are_the_takes_own(ext, fresh):
    first, second = import_bvh("12_01.bvh"), import_bvh("12_01.bvh")
    for obj in (first, second):
        obj.select_set(True)
    bpy.context.view_layer.objects.active = first
    assert bpy.ops.mocapseg.group_takes() == {"FINISHED"}
    result = bpy.context.window_manager.mocapseg_result
    shared = [p.kind for p in result.primitives]
    fresh.mocapseg.min_length = 0.5  # fewer, longer primitives than those grouped
    assert "not those Group Takes shared" in result.note
    fresh.mocapseg.min_length = 0.0  # back: the primitives grouped, and their shared kinds
    assert result.note == "" and [p.kind for p in result.primitives] == shared


def test_a_walk_and_the_same_walk_facing_another_way_in_one_take_share_their_kinds(ext, fresh, tmp_path) -> None:
    path = tmp_path / "12_01_turned.bvh"
    path.write_text(with_a_turned_copy((DATA / "12_01.bvh").read_text()))
    assert bpy.ops.import_anim.bvh(filepath=str(path), update_scene_fps=True) == {"FINISHED"}
    obj = bpy.context.view_layer.objects.active
    seg = ext.mocapseg_addon.api.segment(obj)
    half = seg.frames // 2
    starts = np.array([a for a, _ in seg.segments])
    first, second = seg.kinds[starts < half - 10].tolist(), seg.kinds[starts >= half + 10].tolist()
    assert set(second) <= set(first) and len(set(second)) >= 3
    reps = seg.at(level="repetition")
    assert reps.repetition_count >= 4 and len(set(reps.kinds[reps.repetitions > 0].tolist())) == 1
