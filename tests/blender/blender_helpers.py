"""Helpers for the Blender tests that read Blender data independently of the add-on."""

from __future__ import annotations

import bpy
import numpy as np

from testdata import DATA


def import_bvh(name: str, **options) -> bpy.types.Object:
    """Import a bundled take with Blender's own importer; the armature ends up active."""
    options.setdefault("update_scene_fps", True)
    assert bpy.ops.import_anim.bvh(filepath=str(DATA / name), **options) == {"FINISHED"}
    obj = bpy.context.view_layer.objects.active
    assert obj.type == "ARMATURE"
    return obj


def fcurves(obj: bpy.types.Object):
    """The object's F-curves, read the way each Blender version stores them (independently of the add-on)."""
    ad = obj.animation_data
    if bpy.app.version < (4, 4, 0):
        return list(ad.action.fcurves)
    for layer in ad.action.layers:
        for strip in layer.strips:
            bag = strip.channelbag(ad.action_slot)
            if bag:
                return list(bag.fcurves)
    return []


def action_fcurves(action: bpy.types.Action) -> list:
    """Every F-curve of ``action``, of every slot (an action no object plays, such as a primitive)."""
    if bpy.app.version < (4, 4, 0):
        return list(action.fcurves)
    return [fc for layer in action.layers for strip in layer.strips for bag in strip.channelbags for fc in bag.fcurves]


def curve_keys(curves) -> dict[tuple[str, int], np.ndarray]:
    """Every key's co and handles of ``curves``, exactly, for bit-for-bit comparisons."""
    out = {}
    for fc in curves:
        kp = fc.keyframe_points
        arrays = []
        for attr in ("co", "handle_left", "handle_right"):
            a = np.empty(2 * len(kp))
            kp.foreach_get(attr, a)
            arrays.append(a)
        out[(fc.data_path, fc.array_index)] = np.concatenate(arrays)
    return out


def key_snapshot(obj: bpy.types.Object) -> dict[tuple[str, int], np.ndarray]:
    """Every key of the curves animating ``obj`` (see :func:`curve_keys`)."""
    return curve_keys(fcurves(obj))


def shift_keys(curves, offset: float) -> None:
    """Move every key of ``curves``, with its handles, by ``offset`` frames, as a script would."""
    for fc in curves:
        for attr in ("co", "handle_left", "handle_right"):
            a = np.empty(2 * len(fc.keyframe_points), dtype=np.float32)
            fc.keyframe_points.foreach_get(attr, a)
            a[0::2] += offset
            fc.keyframe_points.foreach_set(attr, a)
        fc.update()


def select_owner(pb: bpy.types.PoseBone):
    """What holds a pose bone's ``select``: the pose bone from Blender 5.0, its armature bone before."""
    return pb if hasattr(pb, "select") else pb.bone


def markers(scene: bpy.types.Scene) -> list[tuple[str, int]]:
    return sorted((m.name, m.frame) for m in scene.timeline_markers)


def count_reads(ext, monkeypatch) -> list:
    """A list that grows by one each time the add-on reads an action (``pose_features.read_steps``)."""
    reads: list = []
    pose_features = ext.mocapseg_addon.pose_features
    read = pose_features.read_steps
    monkeypatch.setattr(pose_features, "read_steps", lambda *a, **k: reads.append(1) or read(*a, **k))
    return reads
