"""Movements that alternate sides, on skeletons made by Blender's own BVH importer (headless, real ``bpy``)."""

from __future__ import annotations

import bpy
import numpy as np

from blender_helpers import import_bvh


def _unlike(X: np.ndarray, M: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.sum((M - X) ** 2, axis=1))))


def test_the_imported_bones_mirror_by_name_and_a_symmetric_jump_lies_on_its_own_mirror(ext, fresh) -> None:
    """01_01's forward jumps use both legs alike: with Paste Flipped's signs each bone's rotation lies near its
    twin's, far nearer than across any other plane (the root's rotation, which holds the heading, left out)."""
    obj = import_bvh("01_01.bvh")
    take = ext.mocapseg_addon.pose_features.read(obj)
    source, sign = take.mirror
    names = [bone for bone, _ in take.columns]
    assert {names[i]: names[j] for i, j in enumerate(source.tolist())}["LeftUpLeg"] == "RightUpLeg"
    assert {names[i]: names[j] for i, j in enumerate(source.tolist())}["LHipJoint"] == "RHipJoint"
    body = [i for i in range(len(names)) if i not in take.heading]
    X = take.features[:, body]
    ours = _unlike(X, (take.features[:, source] * sign)[:, body])
    for plane in ([1.0, -1.0, 1.0, -1.0], [1.0, -1.0, -1.0, 1.0]):
        other = np.tile(plane, len(names) // 4)
        assert ours < 0.5 * _unlike(X, (take.features[:, source] * other)[:, body])


def _key_knee_raises(obj: bpy.types.Object, sides: int, side_s: float, fps: float) -> None:
    """Replace ``obj``'s action by knee raises on alternate legs, ``side_s`` seconds each, keyed every frame on the
    thighs and shins about their own X axes (the rest of the body keyed at its rest pose)."""
    obj.animation_data.action = None
    bpy.context.scene.frame_start = 1
    frames = round(sides * side_s * fps)
    legs = {"Left": ("LeftUpLeg", "LeftLeg"), "Right": ("RightUpLeg", "RightLeg")}
    for pb in obj.pose.bones:
        pb.rotation_euler = (0.0, 0.0, 0.0)
        pb.keyframe_insert("rotation_euler", frame=1)
    for f in range(frames + 1):
        t = f / fps
        side = ("Left", "Right")[int(t // side_s) % 2]
        lift = np.sin(np.pi * (t % side_s) / side_s) ** 2
        for name, (thigh, shin) in legs.items():
            up = lift if name == side else 0.0
            obj.pose.bones[thigh].rotation_euler = (-1.3 * up, 0.0, 0.0)
            obj.pose.bones[shin].rotation_euler = (1.6 * up, 0.0, 0.0)
            obj.pose.bones[thigh].keyframe_insert("rotation_euler", frame=1 + f)
            obj.pose.bones[shin].keyframe_insert("rotation_euler", frame=1 + f)


def test_knee_raises_on_alternate_legs_are_one_bout_a_repetition_a_side_read_from_the_mirror(ext, fresh) -> None:
    """Three raises, left, right, left: too few for a pattern of kinds or for a period of both legs to repeat
    twice, one bout of three when each side is the mirror of the last."""
    obj = import_bvh("12_01.bvh")
    fps = bpy.context.scene.render.fps / bpy.context.scene.render.fps_base
    _key_knee_raises(obj, sides=3, side_s=1.2, fps=fps)
    seg = ext.mocapseg_addon.api.segment(obj, level="repetition")
    reps = [(a, b) for (a, b), n in zip(seg.segment_frames, seg.repetitions.tolist(), strict=True) if n]
    assert len(set(seg.bouts[seg.bouts >= 0].tolist())) == 1 and len(reps) == 3
    assert all(abs((b - a) / fps - 1.2) <= 0.3 for a, b in reps)
    take = ext.mocapseg_addon.pose_features.read(obj)
    blind = ext.core.segment(take.features, fps, level="repetition", heading=take.heading)
    assert not (blind.bouts >= 0).any()


def _toe_height(obj: bpy.types.Object, scene: bpy.types.Scene, first: int, last: int) -> np.ndarray:
    """The lower toe's height per frame ``first``..``last`` (Blender's Z up), from the evaluated pose."""
    toes = [obj.pose.bones[name] for name in ("LeftToeBase", "RightToeBase")]
    heights = []
    for frame in range(first, last + 1):
        scene.frame_set(frame)
        heights.append(min((obj.matrix_world @ pb.head).z for pb in toes))
    return np.array(heights)


def test_each_of_01_01s_ten_jumps_is_one_repetition_starting_on_the_ground(ext, fresh) -> None:
    """01_01's forward jumps, in three runs with turns between, counted by the toes: ten flights (both toes above
    two fifths of their range), each inside a repetition of its own, every repetition starting on the ground."""
    scene = fresh
    obj = import_bvh("01_01.bvh")
    seg = ext.mocapseg_addon.api.segment(obj, level="repetition")
    first, last = (round(f) for f in obj.animation_data.action.frame_range)
    toe = _toe_height(obj, scene, first, last)
    low, high = np.percentile(toe, 1), np.percentile(toe, 99)
    air = (toe - low) / (high - low) > 0.4
    rises = np.flatnonzero(np.diff(air.astype(int)) == 1) + 1 + first  # the frames each flight begins
    flights = [f for f in rises.tolist() if air[f - first : f - first + 6].all()]
    assert len(flights) == 10
    reps = [(a, b) for (a, b), n in zip(seg.segment_frames, seg.repetitions.tolist(), strict=True) if n]
    assert len(reps) == 10
    assert [sum(a <= f < b for f in flights) for a, b in reps] == [1] * 10
    assert all((toe[a - first] - low) / (high - low) < 0.25 for a, _ in reps)
