"""Operators: translate between the user and :mod:`.api`, report, and change nothing on failure."""

from __future__ import annotations

import bpy

from . import api
from .action_io import ActionError, frame_range
from .parameters import DETECTION_NAMES, OUTPUT
from .properties import detection_operator_properties, output_operator_properties

OUTPUT_NAMES = tuple(p.name for p in OUTPUT)


def problem(context: bpy.types.Context) -> str | None:
    """Why the active object cannot be segmented, or None."""
    obj = context.active_object
    if obj is None or obj.type != "ARMATURE":
        return "Make an armature the active object"
    action = obj.animation_data.action if obj.animation_data else None
    if action is None:
        return f"'{obj.name}' has no action to segment"
    first, last = frame_range(action)
    if last - first + 1 < 3:
        return f"Action '{action.name}' is too short ({last - first + 1} frames; 3 needed)"
    return None


class ArmatureActionMixin:
    """Poll and parameter handling shared by the operators that read the action."""

    @classmethod
    def poll(cls, context: bpy.types.Context) -> bool:
        why = problem(context)
        if why:
            cls.poll_message_set(why)
            return False
        return True

    def take_settings(self, context: bpy.types.Context, names: tuple[str, ...]) -> None:
        """Fill every parameter the caller did not set from the scene settings (the panel)."""
        settings = context.scene.mocapseg
        for name in names:
            if not self.properties.is_property_set(name):
                setattr(self, name, getattr(settings, name))

    def detect(self, context: bpy.types.Context):
        seg = api.segment(context.active_object, scene=context.scene, **api.detection_parameters(self))
        summary = (
            f"{seg.boundaries.size} boundaries, {seg.components} components "
            f"({seg.explained_variance:.0%} variance), {seg.timings['total']:.2f} s"
        )
        context.scene.mocapseg.last_summary = f"{context.active_object.name}: {summary}"
        return seg, summary


class MOCAPSEG_OT_detect_boundaries(ArmatureActionMixin, bpy.types.Operator):
    """Find motion-primitive boundaries in the active armature's action and mark each with a timeline marker"""

    bl_idname = "mocapseg.detect_boundaries"
    bl_label = "Detect Boundaries"
    bl_options = {"REGISTER", "UNDO"}
    __annotations__ = {
        **detection_operator_properties(),
        "marker_prefix": output_operator_properties()["marker_prefix"],
    }

    def execute(self, context: bpy.types.Context) -> set[str]:
        self.take_settings(context, (*DETECTION_NAMES, "marker_prefix"))
        try:
            seg, summary = self.detect(context)
        except ActionError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        api.write_markers(context.scene, seg, self.marker_prefix)
        self.report({"INFO"}, summary)
        return {"FINISHED"}


class MOCAPSEG_OT_split_action(ArmatureActionMixin, bpy.types.Operator):
    """Make one new action per motion primitive, cut at the markers (or at a fresh detection)"""

    bl_idname = "mocapseg.split_action"
    bl_label = "Split Into Actions"
    bl_options = {"REGISTER", "UNDO"}
    __annotations__ = {
        "cut_at": bpy.props.EnumProperty(
            name="Cut At",
            items=[
                ("MARKERS", "Markers", "Cut at the prefixed markers (detecting first if there are none)"),
                ("DETECT", "Fresh Detection", "Detect boundaries now and cut there, leaving markers alone"),
            ],
            default="MARKERS",
        ),
        **detection_operator_properties(),
        **output_operator_properties(),
    }

    def execute(self, context: bpy.types.Context) -> set[str]:
        self.take_settings(context, (*DETECTION_NAMES, *OUTPUT_NAMES))
        obj = context.active_object
        try:
            cuts = api.marker_boundaries(context.scene, obj, self.marker_prefix) if self.cut_at == "MARKERS" else []
            if not cuts:
                seg, _ = self.detect(context)
                cuts = seg.boundary_frames.tolist()
            wm = context.window_manager
            wm.progress_begin(0, len(cuts) + 1)
            try:
                actions = api.split(
                    obj,
                    cuts,
                    name_template=self.name_template,
                    start_at_one=self.start_at_one,
                    nla=self.nla,
                    progress=lambda done, _total: wm.progress_update(done),
                )
            finally:
                wm.progress_end()
        except ActionError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        self.report({"INFO"}, f"Made {len(actions)} primitive actions from '{obj.animation_data.action.name}'")
        return {"FINISHED"}


class MOCAPSEG_OT_clear_markers(bpy.types.Operator):
    """Remove the timeline markers mocapseg made, and no others"""

    bl_idname = "mocapseg.clear_markers"
    bl_label = "Clear Markers"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context: bpy.types.Context) -> bool:
        if not context.scene.get(api.MARKER_RECORD):
            cls.poll_message_set("There are no mocapseg markers in this scene")
            return False
        return True

    def execute(self, context: bpy.types.Context) -> set[str]:
        removed = api.clear_markers(context.scene)
        self.report({"INFO"}, f"Removed {removed} markers")
        return {"FINISHED"}


classes = (MOCAPSEG_OT_detect_boundaries, MOCAPSEG_OT_split_action, MOCAPSEG_OT_clear_markers)
register, unregister = bpy.utils.register_classes_factory(classes)
