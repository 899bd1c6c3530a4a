"""What users do to several takes in one scene, in random order: nothing of another take is ever lost.

A hypothesis state machine over three takes (one file imported twice, and a
third) draws Detect, Split, Clear, the granularity sliders, the method,
renames of actions and armatures, duplicated takes, shifted and deleted
keys, bone selections and frame rates.  It keeps its own model of what each
take's markers and primitives must be, from the operators' documented
behaviour only, and checks after every step:

- the scene's markers are the user's own plus, for each take, either a fresh
  Detect at the current settings (the slider re-cut it) or what its last
  Detect made (the slider could not know the take any more);
- no primitive of any take changes or disappears, but those a Split of
  their own source replaces;
- the source keys are bit-identical to what the user left;
- Clear leaves exactly the user's own markers;
- nothing prints a traceback.
"""

from __future__ import annotations

import contextlib
import io
import os
import sys
import tempfile
from collections import Counter
from dataclasses import dataclass, field

import bpy
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st
from hypothesis.stateful import RuleBasedStateMachine, invariant, precondition, rule, run_state_machine_as_test

from blender_helpers import action_fcurves, curve_keys, import_bvh, select_owner, shift_keys

FILES = ("13_32.bvh", "13_32.bvh", "12_01.bvh")
NAMES = ("take", "take_sessionA", "13_32", "12_01", "Armature")
USER_MARKERS = (("my cue", 12), ("prim_900", 140))
PREFIX = "prim_"
GRANULARITY = {"merge_angle": (20.0, 45.0, 90.0, 135.0), "min_length": (0.0, 0.1, 0.3)}
DETECTION = ("method", "cutoff_hz", "filter_order", "variance", "representation", "bones",
             "include_root_location", "fps")  # fmt: skip


def keys_of(action: bpy.types.Action) -> dict[tuple[str, int], bytes]:
    """Every key's coordinates and handles, as bytes: bit-for-bit comparisons of whole dicts."""
    return {k: v.tobytes() for k, v in curve_keys(action_fcurves(action)).items()}


def by_uid(uid: int) -> bpy.types.Action | None:
    return next((a for a in bpy.data.actions if a.session_uid == uid), None)


@dataclass
class Take:
    obj: bpy.types.Object
    action: bpy.types.Action
    keys: dict = field(default_factory=dict)
    markers: list[tuple[str, int]] = field(default_factory=list)
    #: what its last Detect was made from (None: no Detect the slider may re-cut)
    detected: tuple | None = None
    edits: int = 0
    #: primitive action session_uid -> (name, keys) as made
    primitives: dict[int, tuple[str, dict]] = field(default_factory=dict)


@contextlib.contextmanager
def no_traceback():
    """Fail if anything the step runs prints a traceback (Blender prints those of property updates)."""
    with tempfile.TemporaryFile() as err:
        sys.stderr.flush()
        saved_fd, saved = os.dup(2), sys.stderr
        os.dup2(err.fileno(), 2)
        sys.stderr = io.StringIO()
        try:
            yield
        finally:
            text = sys.stderr.getvalue()
            sys.stderr = saved
            os.dup2(saved_fd, 2)
            os.close(saved_fd)
            err.seek(0)
            text += err.read().decode(errors="replace")
        assert "Traceback" not in text, text


class Takes(RuleBasedStateMachine):
    #: the installed extension (set by the test)
    ext = None

    def __init__(self) -> None:
        super().__init__()
        bpy.ops.wm.read_homefile(use_empty=True)
        self.scene = bpy.context.scene
        self.takes: list[Take] = []
        for name in FILES:
            bpy.ops.object.select_all(action="DESELECT") if bpy.context.view_layer.objects else None
            obj = import_bvh(name)
            self.takes.append(Take(obj, obj.animation_data.action, keys_of(obj.animation_data.action)))
        for name, frame in USER_MARKERS:
            self.scene.timeline_markers.new(name, frame=frame)
        self.api = self.ext.mocapseg_addon.api

    # --- the model ---------------------------------------------------------------------------------------

    def activate(self, take: Take) -> None:
        for o in bpy.context.view_layer.objects:
            o.select_set(False)
        take.obj.select_set(True)
        bpy.context.view_layer.objects.active = take.obj

    def state(self, take: Take) -> tuple:
        """What a Detect of ``take`` now is made from: settings but the granularity, fps, keys, selection."""
        panel = self.scene.mocapseg
        selection = ()
        if panel.bones == "SELECTED":
            selection = tuple(pb.name for pb in take.obj.pose.bones if select_owner(pb).select)
        rate = self.scene.render.fps / self.scene.render.fps_base
        return (*(getattr(panel, n) for n in DETECTION), rate, take.edits, selection)

    def fresh(self, take: Take) -> list[tuple[str, int]]:
        """The markers a Detect of ``take`` at the panel's current settings makes."""
        panel = self.scene.mocapseg
        fields = {n: getattr(panel, n) for n in ("method", "cutoff_hz", "filter_order", "variance",
                                                 "representation", "merge_angle", "min_length")}  # fmt: skip
        seg = self.api.segment(take.obj, bones=panel.bones, include_root_location=panel.include_root_location,
                               fps=panel.fps, **fields)  # fmt: skip
        labelled = zip(seg.boundary_frames.tolist(), self.api.marker_labels(seg), strict=True)
        return [(f"{PREFIX}{i:03d}{label}", int(f)) for i, (f, label) in enumerate(labelled, start=2)]

    def slider_moved(self) -> None:
        """The panel re-cuts the active take's Detect when it still describes the take, else changes nothing."""
        take = next((t for t in self.takes if t.obj == bpy.context.view_layer.objects.active), None)
        if take is not None and take.detected is not None and take.detected == self.state(take):
            take.markers = self.fresh(take)

    # --- what users do -------------------------------------------------------------------------------------

    @rule(i=st.integers(0, 5))
    def detect(self, i: int) -> None:
        take = self.takes[i % len(self.takes)]
        self.activate(take)
        try:
            want = self.fresh(take)
        except Exception:  # nothing to detect (no bones selected, say): the operator must refuse too
            want = None
        with no_traceback():
            try:
                bpy.ops.mocapseg.detect_boundaries()
                ok = True
            except RuntimeError:
                ok = False
        assert ok == (want is not None)
        if ok:
            take.markers, take.detected = want, self.state(take)

    @rule(i=st.integers(0, 5))
    def split(self, i: int) -> None:
        take = self.takes[i % len(self.takes)]
        self.activate(take)
        before = {a.session_uid for a in bpy.data.actions}
        with no_traceback():
            try:
                bpy.ops.mocapseg.split_action()
            except RuntimeError:
                return  # refused (only another take's markers in range): nothing changed, as checked below
        after = {a.session_uid for a in bpy.data.actions}
        sharing = [t for t in self.takes if t.action == take.action]  # a duplicate may share its action
        own = set().union(*(t.primitives for t in sharing))
        assert before - after <= own, "a Split removed actions that were not primitives of its own source"
        for t in sharing:
            t.primitives = {}
        take.primitives = {uid: (by_uid(uid).name, keys_of(by_uid(uid))) for uid in after - before}
        assert take.primitives, "a Split made nothing"

    @rule()
    def clear(self) -> None:
        with no_traceback():
            try:
                bpy.ops.mocapseg.clear_markers()
            except RuntimeError:  # nothing of ours to clear (the operator's poll)
                assert not any(t.markers for t in self.takes)
        assert Counter((m.name, m.frame) for m in self.scene.timeline_markers) == Counter(USER_MARKERS)
        for take in self.takes:
            take.markers, take.detected = [], None

    @rule(i=st.integers(0, 5), name=st.sampled_from(tuple(GRANULARITY)), data=st.data())
    def move_slider(self, i: int, name: str, data) -> None:
        self.activate(self.takes[i % len(self.takes)])
        value = data.draw(st.sampled_from(GRANULARITY[name]))
        with no_traceback():
            setattr(self.scene.mocapseg, name, value)
        self.slider_moved()

    @rule(i=st.integers(0, 5), method=st.sampled_from(("hcc+", "hcc", "velocity")))
    def change_method(self, i: int, method: str) -> None:
        self.activate(self.takes[i % len(self.takes)])
        with no_traceback():
            self.scene.mocapseg.method = method  # sets the method's own granularity: the slider moves
        self.slider_moved()

    @rule(i=st.integers(0, 5), name=st.sampled_from(NAMES))
    def rename_action(self, i: int, name: str) -> None:
        self.takes[i % len(self.takes)].action.name = name

    @rule(i=st.integers(0, 5), name=st.sampled_from(NAMES))
    def rename_armature(self, i: int, name: str) -> None:
        self.takes[i % len(self.takes)].obj.name = name

    @precondition(lambda self: len(self.takes) < 5)
    @rule(i=st.integers(0, 5))
    def duplicate_take(self, i: int) -> None:
        self.activate(self.takes[i % len(self.takes)])
        assert bpy.ops.object.duplicate() == {"FINISHED"}
        obj = bpy.context.view_layer.objects.active
        self.takes.append(Take(obj, obj.animation_data.action, keys_of(obj.animation_data.action)))

    @rule(i=st.integers(0, 5), offset=st.sampled_from((-7, 30, 500)))
    def shift_keys(self, i: int, offset: int) -> None:
        take = self.takes[i % len(self.takes)]
        shift_keys(action_fcurves(take.action), offset)
        self.edited(take)

    @precondition(lambda self: all(len(action_fcurves(t.action)[0].keyframe_points) > 150 for t in self.takes))
    @rule(i=st.integers(0, 5))
    def delete_keys(self, i: int) -> None:
        take = self.takes[i % len(self.takes)]
        for fc in action_fcurves(take.action):
            kp = fc.keyframe_points
            for _ in range(25):
                kp.remove(kp[len(kp) - 1], fast=True)
            fc.update()
        self.edited(take)

    def edited(self, take: Take) -> None:
        take.edits += 1
        take.keys = keys_of(take.action)
        for other in self.takes:  # a duplicate made without copying the action shares it
            if other is not take and other.action == take.action:
                other.edits, other.keys = take.edits, take.keys

    @rule(i=st.integers(0, 5), picks=st.lists(st.integers(0, 30), max_size=6))
    def select_bones(self, i: int, picks: list[int]) -> None:
        take = self.takes[i % len(self.takes)]
        for j, pb in enumerate(take.obj.pose.bones):
            select_owner(pb).select = j in picks

    @rule(bones=st.sampled_from(("ALL", "SELECTED")))
    def read_bones(self, bones: str) -> None:
        self.scene.mocapseg.bones = bones

    @rule(fps=st.sampled_from((24, 30, 60, 120)))
    def change_fps(self, fps: int) -> None:
        self.scene.render.fps, self.scene.render.fps_base = fps, 1.0

    # --- what must hold after every step -------------------------------------------------------------------

    @invariant()
    def markers_are_the_users_and_each_takes(self) -> None:
        want = Counter(USER_MARKERS)
        for take in self.takes:
            want.update(take.markers)
        assert Counter((m.name, m.frame) for m in self.scene.timeline_markers) == want

    @invariant()
    def no_primitive_changed_or_disappeared(self) -> None:
        for take in self.takes:
            for uid, (name, keys) in take.primitives.items():
                action = by_uid(uid)
                assert action is not None, f"primitive '{name}' of '{take.obj.name}' is gone"
                assert action.name == name and keys_of(action) == keys, f"primitive '{name}' changed"

    @invariant()
    def source_keys_are_as_the_user_left_them(self) -> None:
        for take in self.takes:
            assert keys_of(take.action) == take.keys


def test_what_users_do_to_several_takes_never_touches_another_take(ext) -> None:
    Takes.ext = ext
    examples = int(os.environ.get("MOCAPSEG_STATEFUL_EXAMPLES", "25"))
    run_state_machine_as_test(Takes, settings=settings(max_examples=examples, stateful_step_count=12, deadline=None,
                                                       database=None, suppress_health_check=list(HealthCheck)))
