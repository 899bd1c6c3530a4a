"""The extension in a real (headless) Blender: installed from its zip, driven through bpy.ops and its API."""

from __future__ import annotations

import itertools
import math
import re
from pathlib import Path

import bpy
import mathutils
import numpy as np
import pytest

from blender_helpers import count_reads, fcurves, import_bvh, key_snapshot, markers, select_owner
from conftest import ROOT, USER_RESOURCES

PATHS = {"QUATERNION": ("rotation_quaternion", 4), "AXIS_ANGLE": ("rotation_axis_angle", 4)}


def reference_features(ext, obj: bpy.types.Object, representation: str = "quaternion") -> tuple[np.ndarray, int]:
    """Features built the slow, obvious way: ``FCurve.evaluate`` at every frame, bone by bone."""
    first, last = (round(f) for f in obj.animation_data.action.frame_range)
    frames = range(first, last + 1)
    curves = {(fc.data_path, fc.array_index): fc for fc in fcurves(obj)}
    columns = []
    for pb in obj.pose.bones:
        path, count = PATHS.get(pb.rotation_mode, ("rotation_euler", 3))
        full = f'pose.bones["{pb.name}"].{path}'
        if not any((full, i) in curves for i in range(count)):
            continue
        values = np.array(
            [
                [curves[(full, i)].evaluate(f) if (full, i) in curves else getattr(pb, path)[i] for i in range(count)]
                for f in frames
            ]
        )
        columns.append(ext.core.features.bone_features(values, pb.rotation_mode, representation))
    return np.hstack(columns), first


def reference_heading(obj: bpy.types.Object, representation: str = "quaternion") -> list[int]:
    """The columns of :func:`reference_features` that turn with the body's heading: its root bones' rotation."""
    curves = {fc.data_path for fc in fcurves(obj)}
    out, at = [], 0
    width = 4 if representation == "quaternion" else 3
    for pb in obj.pose.bones:
        path, _ = PATHS.get(pb.rotation_mode, ("rotation_euler", 3))
        if f'pose.bones["{pb.name}"].{path}' not in curves:
            continue
        if pb.parent is None:
            out += list(range(at, at + width))
        at += width
    return out


def scene_fps(scene) -> float:
    return scene.render.fps / scene.render.fps_base


def test_installed_from_the_zip_with_scipy_from_the_bundled_wheel(ext) -> None:
    import scipy

    assert Path(ext.__file__).is_relative_to(USER_RESOURCES / "extensions")
    assert (Path(ext.__file__).parent / "core" / "hcc.py").exists()
    assert not (Path(ext.__file__).parent / "tests").exists()
    spec_origin = Path(scipy.__file__)
    pip_scipy = not spec_origin.is_relative_to(USER_RESOURCES)
    if pip_scipy:
        pytest.skip(f"scipy is pip-installed in this venv ({spec_origin}), shadowing the bundled wheel")
    assert spec_origin.is_relative_to(USER_RESOURCES / "extensions" / ".local")


def test_the_zip_holds_the_shipped_files_and_nothing_else(extension_zip) -> None:
    import tomllib
    import zipfile

    manifest = tomllib.loads((ROOT / "blender_manifest.toml").read_text())
    wheels = [w.removeprefix("./") for w in manifest["wheels"] if "manylinux" in w]
    names = set(zipfile.ZipFile(extension_zip).namelist())
    assert names == {"blender_manifest.toml", *manifest["build"]["paths"], *wheels}
    assert not any(n.startswith(("dev/", "tests/", "bench/", "tools/")) or "oracle" in n for n in names)


def test_properties_are_the_settings_fields(ext) -> None:
    """The panel's settings and both operators' properties carry each Settings field's default, range and help."""
    groups = [
        bpy.context.scene.mocapseg.bl_rna.properties,
        bpy.ops.mocapseg.detect_boundaries.get_rna_type().properties,
        bpy.ops.mocapseg.split_action.get_rna_type().properties,
    ]
    for name in ext.core.settings.FIELDS:
        want = ext.core.settings.describe(name)
        for props in groups:
            prop = props[name]
            assert (prop.name, prop.description) == (want["label"], want["help"])
            if want["choices"]:
                assert [i.identifier for i in prop.enum_items] == list(want["choices"])
                assert prop.default == want["default"]
            else:
                default = ext.core.Settings().angle if name == "merge_angle" else want["default"]
                assert prop.default == pytest.approx(default)
                assert (prop.hard_min, prop.hard_max) == pytest.approx((want["low"], want["high"]))
    assert bpy.types.MOCAPSEG_PT_view3d.bl_category == bpy.types.MOCAPSEG_PT_dopesheet.bl_category == "MoCap Seg"


@pytest.mark.parametrize("order", ["XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"])
def test_core_euler_convention_is_blenders(ext, order: str) -> None:
    rng = np.random.default_rng(0)
    angles = rng.uniform(-math.pi, math.pi, size=(40, 3))
    q = ext.core.features.euler_to_quaternion(angles, order)
    for a, got in zip(angles, q):
        want = mathutils.Euler(a, order).to_quaternion()
        assert abs(abs(mathutils.Quaternion(got).dot(want)) - 1) < 1e-6  # mathutils works in float32


@pytest.mark.parametrize(
    ("name", "options"),
    [
        ("131_03.bvh", {}),  # 3dsMax skeleton: ZYX legs, ZXY arms -> two Blender orders
        ("10_01.bvh", {}),  # Poser skeleton with fingers, 43 joints
        ("cmuGolf.bvh", {}),  # 59 joints, ZXY everywhere
        ("12_01.bvh", {"rotate_mode": "QUATERNION"}),  # MotionBuilder skeleton, read as quaternions
        ("13_32.bvh", {"use_fps_scale": True, "update_scene_fps": False}),  # keys at sub-frame times
    ],
)
def test_markers_are_core_segment_of_the_same_features(ext, fresh, name: str, options: dict) -> None:
    obj = import_bvh(name, **options)
    if options.get("rotate_mode") == "QUATERNION":
        assert {pb.rotation_mode for pb in obj.pose.bones} == {"QUATERNION"}
    if options.get("use_fps_scale"):
        keys = fcurves(obj)[3].keyframe_points
        assert keys[1].co[0] % 1 != 0  # the importer really scaled times
    features, first = reference_features(ext, obj)
    expected = ext.core.segment(features, scene_fps(fresh)).boundaries + first
    assert bpy.ops.mocapseg.detect_boundaries() == {"FINISHED"}
    got = [m.frame for m in sorted(fresh.timeline_markers, key=lambda m: m.frame)]
    assert len(got) > 0
    np.testing.assert_array_equal(got, expected)
    want = ext.core.segment(features, scene_fps(fresh), heading=reference_heading(obj)).kinds
    names = [m.name for m in sorted(fresh.timeline_markers, key=lambda m: m.frame)][:2]
    assert names == [f"prim_002_k{want[1]}", f"prim_003_k{want[2]}"]  # the segment it starts, and its kind
    result = bpy.context.window_manager.mocapseg_result
    assert (result.armature, result.boundaries) == (obj.name, len(got))


def test_each_marker_starts_the_action_of_its_number(ext, fresh) -> None:
    """Marker ``prim_004_k…`` is where the action ``…_prim004_k…`` starts, at every level."""
    obj = import_bvh("01_01.bvh")  # jumps in runs, turns between them: pieces at every level
    for level in ("primitive", "repetition", "activity"):
        fresh.mocapseg.level = level
        assert bpy.ops.mocapseg.detect_boundaries() == {"FINISHED"}
        assert bpy.ops.mocapseg.split_action() == {"FINISHED"}
        starts = {int(re.search(r"_prim(\d+)", a.name)[1]): round(a.frame_range[0])
                  for a in ext.mocapseg_addon.split.made_from(obj.animation_data.action)}  # fmt: skip
        marked = {int(re.match(r"prim_(\d+)", m.name)[1]): m.frame for m in fresh.timeline_markers}
        assert len(starts) == len(marked) + 1 >= 2, level
        assert marked == {n: f for n, f in starts.items() if n != 1}, level
        assert starts[1] == round(obj.animation_data.action.frame_range[0])


def test_orders_in_the_files_reach_blender(fresh) -> None:
    obj = import_bvh("131_01.bvh")
    assert {pb.rotation_mode for pb in obj.pose.bones} == {"ZYX", "ZXY"}  # the importer keeps each bone's order


def test_a_thumb_that_flips_in_the_file_reads_as_turning_on(ext, fresh) -> None:
    """131_01's RThumb turns by half a turn in one frame and back, four times: Blender keeps that in its keys,
    and the features the add-on reads from them do not."""
    obj = import_bvh("131_01.bvh")
    take = ext.mocapseg_addon.pose_features.read(obj)
    pb = obj.pose.bones["RThumb"]
    first, last = (round(f) for f in obj.animation_data.action.frame_range)
    curves = {(fc.data_path, fc.array_index): fc for fc in fcurves(obj)}
    keyed = [[curves[('pose.bones["RThumb"].rotation_euler', i)].evaluate(f) for i in range(3)]
             for f in range(first, last + 1)]  # fmt: skip
    q = [mathutils.Euler(e, pb.rotation_mode).to_quaternion() for e in keyed]
    assert sum(a.rotation_difference(b).angle > math.radians(150) for a, b in itertools.pairwise(q)) == 8
    j = 4 * take.bones.index("RThumb")
    thumb = take.features[:, j : j + 4]
    turns = 2 * np.arccos(np.clip(np.abs(np.einsum("ij,ij->i", thumb[1:], thumb[:-1])), 0, 1))
    assert np.degrees(turns).max() < 60


def test_operator_parameters_override_the_panel(ext, fresh) -> None:
    obj = import_bvh("131_01.bvh")
    features, first = reference_features(ext, obj, "euler")
    seg = ext.core.segment(features, 60.0, cutoff_hz=4.0, method="velocity")
    bpy.ops.mocapseg.detect_boundaries(fps=60.0, cutoff_hz=4.0, method="velocity", representation="euler")
    assert sorted(m.frame for m in fresh.timeline_markers) == (seg.boundaries + first).tolist()


def test_the_papers_hcc_from_the_panel_setting_with_its_own_angle(ext, fresh) -> None:
    obj = import_bvh("131_03.bvh")
    assert (fresh.mocapseg.method, fresh.mocapseg.merge_angle) == ("hcc+", 30.0)
    fresh.mocapseg.method = "hcc"
    assert fresh.mocapseg.merge_angle == 90.0  # the paper's right angle comes with the paper's method
    features, first = reference_features(ext, obj)
    seg = ext.core.segment(features, scene_fps(fresh), method="hcc")
    assert seg.settings.angle == 90.0
    assert bpy.ops.mocapseg.detect_boundaries() == {"FINISHED"}
    assert sorted(m.frame for m in fresh.timeline_markers) == (seg.boundaries + first).tolist()
    labels = {i.identifier: i.name for i in fresh.mocapseg.bl_rna.properties["method"].enum_items}
    assert labels["hcc"] == "HCC (paper)" and labels["hcc+"] == "HCC+"


def test_an_operator_asked_for_another_method_uses_that_methods_angle(ext, fresh) -> None:
    obj = import_bvh("131_03.bvh")
    features, first = reference_features(ext, obj)
    seg = ext.core.segment(features, scene_fps(fresh), method="hcc")
    assert bpy.ops.mocapseg.detect_boundaries(method="hcc") == {"FINISHED"}
    assert sorted(m.frame for m in fresh.timeline_markers) == (seg.boundaries + first).tolist()


def test_user_markers_survive_and_reruns_replace_only_ours(fresh) -> None:
    import_bvh("131_02.bvh")
    fresh.timeline_markers.new("my cue", frame=5)
    fresh.timeline_markers.new("prim_001", frame=7)  # the user's, despite the name
    bpy.ops.mocapseg.detect_boundaries()
    first = markers(fresh)
    bpy.ops.mocapseg.detect_boundaries(cutoff_hz=2.0)
    second = markers(fresh)
    assert ("my cue", 5) in second and ("prim_001", 7) in second
    assert first != second
    ours = [m for m in second if m not in {("my cue", 5), ("prim_001", 7)}]
    moved = fresh.timeline_markers[-1]  # the user moves one of ours: it becomes theirs
    moved.frame += 1
    assert bpy.ops.mocapseg.clear_markers() == {"FINISHED"}
    left = markers(fresh)
    assert left == sorted([("my cue", 5), ("prim_001", 7), (moved.name, moved.frame)])
    assert len(ours) > 3


def test_split_covers_the_take_and_plays_the_same_poses(ext, fresh, tmp_path) -> None:
    obj = import_bvh("131_03.bvh")
    source = obj.animation_data.action
    before = key_snapshot(obj)
    bpy.ops.mocapseg.detect_boundaries()
    cuts = sorted(m.frame for m in fresh.timeline_markers)
    assert bpy.ops.mocapseg.split_action(nla=True) == {"FINISHED"}
    made = [a for a in bpy.data.actions if a.name.startswith(f"{source.name}_prim")]
    made.sort(key=lambda a: a.name)
    assert len(made) == len(cuts) + 1
    first, last = (round(f) for f in source.frame_range)
    ranges = [tuple(round(f) for f in a.frame_range) for a in made]
    assert ranges[0][0] == first and ranges[-1][1] == last
    assert all(a[1] == b[0] for a, b in itertools.pairwise(ranges))  # no gaps: neighbours share the cut frame
    assert [r[0] for r in ranges[1:]] == cuts
    assert all(a.use_fake_user for a in made)
    # same poses at matching frames: play the source, then each primitive, and compare bone matrices
    samples = {}
    for frame in range(first, last + 1, 7):
        fresh.frame_set(frame)
        samples[frame] = [pb.matrix_basis.copy() for pb in obj.pose.bones]
    addon = ext.mocapseg_addon
    for action, (a, b) in zip(made, ranges):
        slot = action.slots[0] if bpy.app.version >= (4, 4, 0) else None
        obj.animation_data.action = None
        addon.action_io.assign(obj, action, slot)
        for frame in (f for f in samples if a <= f <= b):
            fresh.frame_set(frame)
            for got, want in zip((pb.matrix_basis for pb in obj.pose.bones), samples[frame]):
                assert np.allclose(np.array(got), np.array(want), atol=1e-5)
    addon.action_io.assign(obj, source, source.slots[0] if bpy.app.version >= (4, 4, 0) else None)
    # NLA: one strip per primitive at its frames
    track = obj.animation_data.nla_tracks[-1]
    assert [(int(s.frame_start), int(s.frame_end)) for s in track.strips] == ranges
    # the source is untouched, bit for bit
    after = key_snapshot(obj)
    assert before.keys() == after.keys()
    assert all(np.array_equal(before[k], after[k]) for k in before)
    # and everything survives a save and reload
    path = tmp_path / "split.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    bpy.ops.wm.open_mainfile(filepath=str(path))
    reloaded = {a.name: tuple(round(f) for f in a.frame_range) for a in bpy.data.actions}
    assert all(reloaded[a] == r for a, r in zip([m for m in reloaded if m.startswith("131_03_prim")], ranges))
    assert len([m for m in reloaded if m.startswith("131_03_prim")]) == len(ranges)


def test_split_from_scratch_starting_at_frame_one(ext, fresh) -> None:
    obj = import_bvh("12_01.bvh")
    assert not fresh.timeline_markers
    bpy.ops.mocapseg.split_action(start_at_one=True, name_template="clip_{index}_{start}-{end}")
    made = sorted((a for a in bpy.data.actions if a.name.startswith("clip_")), key=lambda a: int(a.name.split("_")[1]))
    assert len(made) > 2
    assert all(round(a.frame_range[0]) == 1 for a in made)
    assert not fresh.timeline_markers  # a fresh detection does not leave markers behind
    name = made[1].name
    start, end = (int(x) for x in name.split("_")[2].split("-"))
    assert round(made[1].frame_range[1]) == end - start + 1
    if bpy.app.version >= (4, 4, 0):
        assert made[1].slots[0].target_id_type == "OBJECT"
    assert obj.animation_data.action.name == "12_01"


def test_split_follows_markers_the_animator_moved(ext, fresh) -> None:
    import_bvh("13_32.bvh")
    for frame in (100, 200):
        fresh.timeline_markers.new("prim_hand", frame=frame)
    bpy.ops.mocapseg.split_action()
    made = sorted(a.name for a in bpy.data.actions if "_prim" in a.name)
    assert [tuple(round(f) for f in bpy.data.actions[n].frame_range) for n in made] == [
        (1, 100),
        (100, 200),
        (200, 337),
    ]


# --- bad input: an error, and nothing changed ---------------------------------------------------


def state(scene):
    obj = bpy.context.view_layer.objects.active
    keys = key_snapshot(obj) if obj is not None and obj.animation_data and obj.animation_data.action else {}
    return markers(scene), sorted(a.name for a in bpy.data.actions), keys


def assert_refused(scene, message: str, op=None) -> None:
    before = state(scene)
    for call in (op or bpy.ops.mocapseg.detect_boundaries, bpy.ops.mocapseg.split_action):
        with pytest.raises(RuntimeError, match=message):
            call()
    after = state(scene)
    assert before[:2] == after[:2]
    assert before[2].keys() == after[2].keys()
    assert all(np.array_equal(before[2][k], after[2][k], equal_nan=True) for k in before[2])


def test_no_armature(fresh) -> None:
    assert_refused(fresh, "Make an armature the active object")
    bpy.ops.object.empty_add()
    fresh.timeline_markers.new("keep", frame=3)
    assert_refused(fresh, "Make an armature the active object")


def test_no_action(fresh) -> None:
    obj = import_bvh("12_01.bvh")
    obj.animation_data.action = None
    assert_refused(fresh, "has no action")


def test_action_too_short(fresh) -> None:
    obj = import_bvh("12_01.bvh")
    for fc in fcurves(obj):
        kp = fc.keyframe_points
        while len(kp) > 2:
            kp.remove(kp[len(kp) - 1], fast=True)
        fc.update()
    assert_refused(fresh, "too short")


def test_no_rotation_curves(fresh) -> None:
    obj = import_bvh("12_01.bvh")
    for fc in fcurves(obj):
        if "rotation" in fc.data_path:
            fc.data_path = fc.data_path.replace("rotation_euler", "scale")
    assert_refused(fresh, "no rotation curves")


def test_nan_keys(fresh) -> None:
    obj = import_bvh("12_01.bvh")
    fc = next(f for f in fcurves(obj) if "rotation" in f.data_path)
    co = np.empty(2 * len(fc.keyframe_points))
    fc.keyframe_points.foreach_get("co", co)
    co[21] = np.nan
    fc.keyframe_points.foreach_set("co", co)
    assert_refused(fresh, "NaN")


def test_selected_bones_only_needs_a_selection(fresh) -> None:
    obj = import_bvh("12_01.bvh")
    for pb in obj.pose.bones:
        select_owner(pb).select = False
    with pytest.raises(RuntimeError, match="no bones selected"):
        bpy.ops.mocapseg.detect_boundaries(bones="SELECTED")
    assert not fresh.timeline_markers
    legs = [pb for pb in obj.pose.bones if "Leg" in pb.name or "Foot" in pb.name]
    for pb in legs:
        select_owner(pb).select = True
    bpy.ops.mocapseg.detect_boundaries(bones="SELECTED")
    assert fresh.timeline_markers  # the legs alone still walk


def test_bad_name_template_changes_nothing(fresh) -> None:
    import_bvh("12_01.bvh")
    before = sorted(a.name for a in bpy.data.actions)
    with pytest.raises(RuntimeError, match="template"):
        bpy.ops.mocapseg.split_action(name_template="{shot}_{index}")
    assert sorted(a.name for a in bpy.data.actions) == before


def test_clear_without_markers_is_greyed_out(fresh) -> None:
    fresh.timeline_markers.new("keep", frame=3)
    with pytest.raises(RuntimeError, match="no mocapseg markers"):
        bpy.ops.mocapseg.clear_markers()
    assert markers(fresh) == [("keep", 3)]


def test_granularity_and_minimum_length_reach_the_markers(ext, fresh) -> None:
    obj = import_bvh("131_03.bvh")
    features, first = reference_features(ext, obj)
    seg = ext.core.segment(features, scene_fps(fresh), merge_angle=60.0, min_length=0.25)
    assert bpy.ops.mocapseg.detect_boundaries(merge_angle=60.0, min_length=0.25) == {"FINISHED"}
    assert sorted(m.frame for m in fresh.timeline_markers) == (seg.boundaries + first).tolist()
    assert np.diff(seg.boundaries).min() >= 0.25 * scene_fps(fresh)


@pytest.mark.parametrize("fps", [-120.0, math.nan])
def test_negative_or_nan_fps_is_an_error(ext, fresh, fps: float) -> None:
    obj = import_bvh("12_01.bvh")
    with pytest.raises(ext.mocapseg_addon.api.ActionError, match="fps must be 0"):
        ext.mocapseg_addon.api.segment(obj, fps=fps)
    assert ext.mocapseg_addon.api.segment(obj, fps=0).fps == scene_fps(fresh)


def test_a_failed_split_leaves_the_last_result_as_it_was(fresh) -> None:
    obj = import_bvh("12_01.bvh")
    bpy.ops.mocapseg.detect_boundaries()
    result = bpy.context.window_manager.mocapseg_result
    before = (result.armature, result.boundaries, result.seconds)
    with pytest.raises(RuntimeError, match="template"):
        bpy.ops.mocapseg.split_action(cut_at="DETECT", name_template="{shot}", cutoff_hz=2.0)
    assert (result.armature, result.boundaries, result.seconds) == before
    assert obj.animation_data.action.name == "12_01"


def test_the_granularity_slider_recuts_the_cached_detection_without_reading_the_action(ext, fresh, monkeypatch) -> None:
    obj = import_bvh("131_03.bvh")
    features, first = reference_features(ext, obj)
    reads = count_reads(ext, monkeypatch)
    assert bpy.ops.mocapseg.detect_boundaries() == {"FINISHED"}
    assert len(reads) == 1
    seen = {}
    for merge_angle, min_length in ((0.0, 0.0), (60.0, 0.0), (120.0, 0.0), (180.0, 0.0), (60.0, 0.3)):
        fresh.mocapseg.merge_angle, fresh.mocapseg.min_length = merge_angle, min_length
        want = ext.core.segment(features, scene_fps(fresh), merge_angle=merge_angle, min_length=min_length)
        seen[merge_angle, min_length] = frames = sorted(m.frame for m in fresh.timeline_markers)
        assert frames == (want.boundaries + first).tolist()
    assert len(reads) == 1  # every re-cut came from the cache, from the finest end to the coarsest
    scale = [set(seen[a, 0.0]) for a in (0.0, 60.0, 120.0, 180.0)]
    assert all(coarse <= fine for fine, coarse in itertools.pairwise(scale))
    assert scale[0] > scale[-1] and scale[-1]  # at the coarsest end the longest rest stays
    result = bpy.context.window_manager.mocapseg_result
    assert len(result.primitives) == want.boundaries.size + 1
    assert [p.start for p in result.primitives][1:] == (want.boundaries + first).tolist()
    assert result.primitives[1].strength == pytest.approx(want.strengths[0])
    bpy.ops.mocapseg.jump_to_frame(frame=result.primitives[2].start)
    assert fresh.frame_current == result.primitives[2].start
    # a filter setting changed: the cached detection no longer applies, the markers stay until the next Detect
    before = markers(fresh)
    fresh.mocapseg.cutoff_hz = 2.0
    fresh.mocapseg.merge_angle = 90.0
    assert markers(fresh) == before and len(reads) == 1
    bpy.ops.mocapseg.detect_boundaries()
    assert len(reads) == 2


def _edit_one_value(fc) -> None:
    kp = fc.keyframe_points
    kp[len(kp) // 2].co.y += 0.3


def _edit_by_foreach_set(fc) -> None:
    kp = fc.keyframe_points
    co = np.empty(2 * len(kp), dtype=np.float32)
    kp.foreach_get("co", co)
    co[len(kp) | 1] += 0.3  # a value in the middle of the take
    kp.foreach_set("co", co)
    fc.update()


def _add_a_modifier(fc) -> None:
    fc.modifiers.new("NOISE").strength = 0.5


def _delete_a_middle_key(fc) -> None:
    kp = fc.keyframe_points
    kp.remove(kp[len(kp) // 2])


@pytest.mark.parametrize("edit", [_edit_one_value, _edit_by_foreach_set, _add_a_modifier, _delete_a_middle_key])
def test_the_slider_notices_an_edit_of_one_key_in_the_middle_of_the_take(ext, fresh, edit) -> None:
    """A move checks the keys only when Blender's dependency graph heard of an edit, and the outline of every
    curve always: an edit of one key, by any of the ways a script makes one, stops the re-cut."""
    obj = import_bvh("131_03.bvh")
    assert bpy.ops.mocapseg.detect_boundaries() == {"FINISHED"}
    fresh.mocapseg.merge_angle = 60.0  # a first move, re-cut
    before = markers(fresh)
    assert bpy.context.window_manager.mocapseg_result.note == ""
    edit(next(fc for fc in fcurves(obj) if fc.data_path.endswith("rotation_euler")))
    fresh.mocapseg.merge_angle = 120.0
    assert markers(fresh) == before
    assert "keys or bones" in bpy.context.window_manager.mocapseg_result.note


# --- takes side by side, names, faithful splits ------------------------------------------------


def test_two_takes_in_one_scene_keep_their_own_markers(ext, fresh) -> None:
    a = import_bvh("131_03.bvh")
    bpy.ops.object.select_all(action="DESELECT")
    b = import_bvh("131_02.bvh")
    for obj in (a, b):
        bpy.context.view_layer.objects.active = obj
        assert bpy.ops.mocapseg.detect_boundaries() == {"FINISHED"}
    api = ext.mocapseg_addon.api
    own = {obj.name: api.segment(obj).boundary_frames.tolist() for obj in (a, b)}
    assert sorted(m.frame for m in fresh.timeline_markers) == sorted(own[a.name] + own[b.name])  # interleaved
    for obj in (a, b):
        bpy.context.view_layer.objects.active = obj
        assert api.marker_boundaries(fresh, obj) == sorted(set(own[obj.name]))
        assert bpy.ops.mocapseg.split_action() == {"FINISHED"}
        made = sorted((x for x in bpy.data.actions if x.get("mocapseg_source") == obj.animation_data.action.name),
                      key=lambda x: x.frame_range[0])  # fmt: skip
        assert [round(x.frame_range[0]) for x in made[1:]] == sorted(set(own[obj.name]))
    # Detect on one take again replaces its markers only
    bpy.context.view_layer.objects.active = a
    bpy.ops.mocapseg.detect_boundaries(cutoff_hz=2.0)
    assert set(own[b.name]) <= {m.frame for m in fresh.timeline_markers}
    # a take with no markers of its own, only another take's in its range: Split says whose they are
    api.clear_markers(fresh, b)
    bpy.context.view_layer.objects.active = b
    with pytest.raises(RuntimeError, match=f"were made for '{a.name}'"):
        bpy.ops.mocapseg.split_action()


@pytest.mark.parametrize("prefix", ["", "x" * 70, "動" * 21])
def test_prefixes_that_cannot_make_names_are_refused_before_anything_changes(ext, fresh, prefix: str) -> None:
    import_bvh("12_01.bvh")
    limit = ext.mocapseg_addon.markers.MARKER_NAME_LIMIT
    fits = prefix and len(prefix.encode()) + 3 <= limit
    if fits:
        assert bpy.ops.mocapseg.detect_boundaries(marker_prefix=prefix) == {"FINISHED"}
        assert all(m.name.startswith(prefix) for m in fresh.timeline_markers)
        return
    before = markers(fresh)
    with pytest.raises(RuntimeError, match="marker prefix"):
        bpy.ops.mocapseg.detect_boundaries(marker_prefix=prefix)
    with pytest.raises(RuntimeError, match="marker prefix"):
        bpy.ops.mocapseg.split_action(marker_prefix=prefix)
    assert markers(fresh) == before and not ext.mocapseg_addon.markers.has_markers(fresh)


def test_long_names_are_shortened_so_the_index_survives_and_a_second_split_replaces_the_first(ext, fresh) -> None:
    obj = import_bvh("12_01.bvh")
    limit = ext.mocapseg_addon.markers.ID_NAME_LIMIT
    obj.animation_data.action.name = "take_" + "é" * ((limit - 5) // 2)  # as long as a name can be, in bytes
    bpy.ops.mocapseg.split_action(nla=True)
    made = sorted(a.name for a in bpy.data.actions if a.get("mocapseg_source"))
    assert len(made) > 3 and all(len(n.encode()) <= limit for n in made)
    numbers = [re.search(r"prim(\d{3})_k\d+$", n) for n in made]
    assert all(numbers) and [int(m.group(1)) for m in numbers] == list(range(1, len(made) + 1))
    bpy.ops.mocapseg.split_action(nla=True)
    again = sorted(a.name for a in bpy.data.actions if a.get("mocapseg_source"))
    assert again == made  # replaced, not made again as .001
    tracks = [t.name for t in obj.animation_data.nla_tracks]
    assert len(tracks) == 1 and tracks[0].endswith(" primitives") and len(tracks[0].encode()) <= 63


def test_each_primitive_is_the_source_trimmed_with_every_curve_and_key_attribute(ext, fresh) -> None:
    obj = import_bvh("131_03.bvh")
    curves = fcurves(obj)
    noisy, muted, eased = curves[5], curves[9], curves[12]
    noise = noisy.modifiers.new("NOISE")
    noise.strength, noise.scale = 0.3, 7.0
    muted.mute = True
    muted.lock = True
    kp = eased.keyframe_points
    for k in list(kp)[::3]:
        k.easing, k.amplitude, k.type, k.interpolation = "EASE_IN", 1.5, "BREAKDOWN", "ELASTIC"
    obj["energy"] = 0.0  # a custom property animated in the same action
    for frame, value in ((1, 0.0), (400, 2.0), (900, -1.0)):
        obj["energy"] = value
        obj.keyframe_insert('["energy"]', frame=frame)
    bpy.ops.mocapseg.detect_boundaries()
    assert bpy.ops.mocapseg.split_action() == {"FINISHED"}
    source = obj.animation_data.action
    made = [a for a in bpy.data.actions if a.get("mocapseg_source") == source.name]
    source_curves = {(fc.data_path, fc.array_index): fc for fc in fcurves(obj)}
    attributes = ("mute", "lock", "hide", "extrapolation", "color_mode", "auto_smoothing")
    key_attributes = ("interpolation", "easing", "amplitude", "back", "period", "type", "handle_left_type",
                      "handle_right_type")  # fmt: skip
    addon = ext.mocapseg_addon
    for action in made:
        a, b = (round(f) for f in action.frame_range)
        copies = {(fc.data_path, fc.array_index): fc for fc in addon.action_io.all_fcurves(action)}
        assert copies.keys() == source_curves.keys()
        for key, fc in copies.items():
            src = source_curves[key]
            assert [getattr(fc, x) for x in attributes] == [getattr(src, x) for x in attributes]
            assert (fc.group.name if fc.group else None) == (src.group.name if src.group else None)
            assert [(m.type, m.mute) for m in fc.modifiers] == [(m.type, m.mute) for m in src.modifiers]
            for m, n in zip(fc.modifiers, src.modifiers):
                assert (m.strength, m.scale, m.phase) == (n.strength, n.scale, n.phase)
            inside = [k for k in src.keyframe_points if a <= k.co[0] <= b]
            got = {round(k.co[0], 4): k for k in fc.keyframe_points}
            for i, k in enumerate(inside):
                # a key next to a cut inside a Bezier segment keeps its shape with a free handle on that side
                same = key_attributes if 0 < i < len(inside) - 1 else key_attributes[:-2]
                assert [getattr(got[round(k.co[0], 4)], x) for x in same] == [getattr(k, x) for x in same]
            for frame in range(a, b + 1):
                assert fc.evaluate(frame) == pytest.approx(src.evaluate(frame), abs=1e-6), (key, frame)


def test_handles_are_copied_wherever_they_shape_the_curve(ext, fresh) -> None:
    obj = import_bvh("131_03.bvh")
    curves = fcurves(obj)
    free, bezier, plain = curves[3], curves[4], curves[6]  # linear keys with the user's handles; Bezier; linear
    kp = free.keyframe_points
    for k in kp:
        k.handle_left_type = k.handle_right_type = "FREE"
    co = np.empty(2 * len(kp), dtype=np.float32)
    kp.foreach_get("co", co)
    kp.foreach_set("handle_left", co - np.tile(np.float32([0.3, -0.1]), len(kp)))
    kp.foreach_set("handle_right", co + np.tile(np.float32([0.3, 0.2]), len(kp)))
    for k in bezier.keyframe_points:
        k.interpolation = "BEZIER"
    bezier.update()  # auto-clamped handles, now in use
    keys = ext.mocapseg_addon.action_io.Keys
    assert "handle_left" in keys.read(free).values and "handle_left" in keys.read(bezier).values
    assert "handle_left" not in keys.read(plain).values  # Blender sets them itself before they are ever used
    bpy.ops.mocapseg.detect_boundaries()
    assert bpy.ops.mocapseg.split_action() == {"FINISHED"}
    made = [a for a in bpy.data.actions if a.get("mocapseg_source")]
    for src in (free, bezier):
        want = {round(k.co[0]): (tuple(k.handle_left), tuple(k.handle_right)) for k in src.keyframe_points}
        for action in made:
            fc = next(c for c in ext.mocapseg_addon.action_io.all_fcurves(action)
                      if (c.data_path, c.array_index) == (src.data_path, src.array_index))  # fmt: skip
            got = {round(k.co[0]): (tuple(k.handle_left), tuple(k.handle_right)) for k in fc.keyframe_points}
            assert got == {f: want[f] for f in got}


def test_a_stray_key_far_away_neither_stretches_the_take_nor_freezes_blender(ext, fresh) -> None:
    obj = import_bvh("13_32.bvh")
    features, first = reference_features(ext, obj)
    location = next(fc for fc in fcurves(obj) if fc.data_path.endswith(".location"))
    location.keyframe_points.insert(1e7, 0.0)  # on a curve that is not segmented
    want = ext.core.segment(features, scene_fps(fresh)).boundaries + first
    assert bpy.ops.mocapseg.detect_boundaries() == {"FINISHED"}
    assert sorted(m.frame for m in fresh.timeline_markers) == want.tolist()
    assert bpy.ops.mocapseg.split_action() == {"FINISHED"}
    made = [a for a in bpy.data.actions if a.get("mocapseg_source")]
    assert max(a.frame_range[1] for a in made) == 337
    rotation = next(fc for fc in fcurves(obj) if "rotation" in fc.data_path)
    rotation.keyframe_points.insert(1e7, 0.0)  # on a curve that is: refused, naming it
    with pytest.raises(RuntimeError, match=rf"more than 1,000,000\): curve {re.escape(rotation.data_path)}"):
        bpy.ops.mocapseg.detect_boundaries()


def test_an_action_without_keys_says_so(fresh) -> None:
    obj = import_bvh("12_01.bvh")
    for fc in fcurves(obj):
        fc.keyframe_points.clear()
    assert_refused(fresh, "has no keyframes")


def test_a_cancelled_split_leaves_nothing_half_made_and_the_earlier_split_as_it_was(ext, fresh) -> None:
    obj = import_bvh("131_03.bvh")
    api = ext.mocapseg_addon.api
    before = key_snapshot(obj)
    seg = api.segment(obj)
    first = api.split(obj, seg.boundary_frames.tolist()[:5], nla=True)
    earlier = {a.name: tuple(a.frame_range) for a in first}
    run = api.split_steps(obj, seg, nla=True)
    curves = len(ext.mocapseg_addon.action_io.all_fcurves(obj.animation_data.action))
    progress = [next(run) for _ in range(curves + 3)]  # each curve read, then three primitives made
    assert progress == [(i, curves + seg.boundaries.size + 1) for i in range(1, curves + 4)]
    assert len([a for a in bpy.data.actions if a.get("mocapseg_source")]) == len(first) + 3
    run.close()  # what Esc does in the panel
    made = {a.name: tuple(a.frame_range) for a in bpy.data.actions if a.get("mocapseg_source")}
    assert made == earlier
    assert [t.name for t in obj.animation_data.nla_tracks] == ["131_03 primitives"]
    assert not any(a.name.startswith("mocapseg-replaced") for a in bpy.data.actions)
    after = key_snapshot(obj)
    assert all(np.array_equal(before[k], after[k]) for k in before)


def test_detect_in_steps_reports_each_bone_and_a_cancel_changes_nothing(ext, fresh) -> None:
    obj = import_bvh("131_03.bvh")
    api = ext.mocapseg_addon.api
    fresh.timeline_markers.new("my cue", frame=5)
    bpy.ops.mocapseg.detect_boundaries()
    before = markers(fresh)
    record = ext.mocapseg_addon.markers.load(fresh)
    steps = list(api.segment_steps(obj, method="hcc"))
    bones = len({fc.data_path for fc in fcurves(obj) if "rotation" in fc.data_path})
    assert steps == [(i, bones + 1) for i in range(bones + 1)]  # one step per bone read, one to segment
    run = api.segment_steps(obj, method="hcc")
    [next(run) for _ in range(3)]
    run.close()  # what Esc does in the panel
    assert markers(fresh) == before and ext.mocapseg_addon.markers.load(fresh) == record


def test_the_panel_button_path_runs_without_a_window_too(fresh) -> None:
    import_bvh("13_32.bvh")
    assert bpy.ops.mocapseg.detect_boundaries("INVOKE_DEFAULT") == {"FINISHED"}  # headless: no modal, at once
    assert len(fresh.timeline_markers) > 1
    assert bpy.ops.mocapseg.split_action("INVOKE_DEFAULT") == {"FINISHED"}
    assert len([a for a in bpy.data.actions if a.get("mocapseg_source")]) > 1
