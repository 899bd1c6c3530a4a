"""A take is its armature and action as data-blocks: renames, duplicates and imports of the same file twice
never touch another take, and the granularity slider re-cuts only a Detect that still describes its take."""

from __future__ import annotations

import bpy
import pytest

from blender_helpers import fcurves, import_bvh, markers, select_owner, shift_keys

SLOTTED = bpy.app.version >= (4, 4, 0)


def split_ranges(action: bpy.types.Action) -> dict[str, tuple[float, float]]:
    return {a.name: tuple(a.frame_range) for a in bpy.data.actions if a.get("mocapseg_source_action") == action}


def test_a_split_replaces_only_the_primitives_of_its_own_source_whatever_the_names(ext, fresh) -> None:
    a = import_bvh("12_01.bvh")
    a.animation_data.action.name = "take"
    assert bpy.ops.mocapseg.split_action() == {"FINISHED"}
    made = split_ranges(a.animation_data.action)
    assert len(made) > 3
    a.animation_data.action.name = "take_sessionA"
    bpy.ops.object.select_all(action="DESELECT")
    b = import_bvh("13_32.bvh")
    b.animation_data.action.name = "take"
    assert bpy.ops.mocapseg.split_action() == {"FINISHED"}
    assert split_ranges(a.animation_data.action) == made  # every one of A's, with its frames
    assert split_ranges(b.animation_data.action) and not set(split_ranges(b.animation_data.action)) & set(made)


def test_clear_removes_every_marker_made_however_many_share_a_name_and_a_frame(ext, fresh) -> None:
    fresh.timeline_markers.new("my cue", frame=40)
    takes = [import_bvh("131_03.bvh"), import_bvh("131_03.bvh")]
    for obj in takes:
        bpy.context.view_layer.objects.active = obj
        assert bpy.ops.mocapseg.detect_boundaries() == {"FINISHED"}
    ours = len(fresh.timeline_markers) - 1  # the same markers twice over
    assert ours % 2 == 0
    assert bpy.ops.mocapseg.clear_markers() == {"FINISHED"}
    assert markers(fresh) == [("my cue", 40)] and ours > 2
    assert not bpy.ops.mocapseg.clear_markers.poll()
    # one take's markers only: exactly its own, though the other's have the same names and frames
    for obj in takes:
        bpy.context.view_layer.objects.active = obj
        bpy.ops.mocapseg.detect_boundaries()
    ext.mocapseg_addon.api.clear_markers(fresh, takes[0])
    assert len(fresh.timeline_markers) == 1 + ours // 2


def test_renaming_the_action_or_the_armature_keeps_the_markers_theirs(ext, fresh) -> None:
    obj = import_bvh("131_03.bvh")
    bpy.ops.mocapseg.detect_boundaries()
    first = markers(fresh)
    obj.animation_data.action.name = "renamed take"
    bpy.ops.mocapseg.detect_boundaries()
    assert markers(fresh) == first  # replaced, not added beside
    obj.name = "renamed armature"
    bpy.ops.mocapseg.detect_boundaries()
    assert markers(fresh) == first
    bpy.ops.mocapseg.clear_markers()
    assert markers(fresh) == []


def note() -> str:
    return bpy.context.window_manager.mocapseg_result.note


def test_the_slider_leaves_the_markers_of_a_changed_take_and_says_why(ext, fresh) -> None:
    obj = import_bvh("131_03.bvh")
    settings = fresh.mocapseg
    settings.bones = "SELECTED"
    for pb in obj.pose.bones:
        select_owner(pb).select = pb.name.startswith("Left")
    assert bpy.ops.mocapseg.detect_boundaries() == {"FINISHED"}
    settings.merge_angle = 90.0
    recut = markers(fresh)
    assert note() == ""
    for pb in obj.pose.bones:  # a new selection: the detection was made from other bones
        select_owner(pb).select = pb.name.startswith("Right")
    settings.merge_angle = 30.0
    assert markers(fresh) == recut and "keys or bones" in note()
    for pb in obj.pose.bones:  # the selection it was made from: the slider works again
        select_owner(pb).select = pb.name.startswith("Left")
    settings.merge_angle = 30.0
    assert markers(fresh) != recut and note() == ""
    recut = markers(fresh)
    shift_keys(fcurves(obj), 500)  # every key moved by 500 frames
    settings.merge_angle = 90.0
    assert markers(fresh) == recut and "keys or bones" in note()


@pytest.mark.parametrize("prefix", ["", "x" * 62])
def test_a_bad_prefix_under_the_slider_is_said_in_the_panel_not_printed(ext, fresh, prefix: str, capfd) -> None:
    import_bvh("13_32.bvh")
    bpy.ops.mocapseg.detect_boundaries()
    before = markers(fresh)
    fresh.mocapseg.marker_prefix = prefix
    fresh.mocapseg.merge_angle = 90.0
    assert markers(fresh) == before and "marker prefix" in note()
    assert "Traceback" not in capfd.readouterr().err


def test_a_splits_own_detection_is_never_recut_into_markers(ext, fresh) -> None:
    import_bvh("13_32.bvh")
    assert bpy.ops.mocapseg.split_action() == {"FINISHED"}  # no markers: it detected by itself
    fresh.mocapseg.merge_angle = 90.0
    assert markers(fresh) == [] and "run Detect" in note()


@pytest.mark.skipif(not SLOTTED, reason="action slots came with Blender 4.4")
def test_an_armature_playing_another_objects_slot_is_told_so(ext, fresh) -> None:
    obj = import_bvh("13_32.bvh")
    action = obj.animation_data.action
    other = bpy.data.objects.new("Prop", None)
    fresh.collection.objects.link(other)
    other.animation_data_create()
    other.animation_data.action = action
    slot = action.slots.new("OBJECT", "Prop")
    other.animation_data.action_slot = slot
    obj.animation_data.action_slot = slot
    with pytest.raises(RuntimeError, match=r"plays slot 'Prop'.*also 'Prop''s"):
        bpy.ops.mocapseg.detect_boundaries()
