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


def key_snapshot(obj: bpy.types.Object) -> dict[tuple[str, int], np.ndarray]:
    """Every key's co and handles, exactly, for bit-for-bit comparisons."""
    out = {}
    for fc in fcurves(obj):
        kp = fc.keyframe_points
        arrays = []
        for attr in ("co", "handle_left", "handle_right"):
            a = np.empty(2 * len(kp))
            kp.foreach_get(attr, a)
            arrays.append(a)
        out[(fc.data_path, fc.array_index)] = np.concatenate(arrays)
    return out


def markers(scene: bpy.types.Scene) -> list[tuple[str, int]]:
    return sorted((m.name, m.frame) for m in scene.timeline_markers)
