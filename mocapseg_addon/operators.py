"""Operators: translate between the user and :mod:`.api`, report, and change nothing on failure."""

import bpy

from .. import core
from . import api, live
from .action_io import ActionError, all_fcurves, frame_range
from .properties import MARKER_PREFIX, READ_NAMES, DetectionProperties, GranularityProperties, OutputProperties


def problem(context: bpy.types.Context) -> str | None:
    """Why the active object cannot be segmented, or None."""
    obj = context.active_object
    if obj is None or obj.type != "ARMATURE":
        return "Make an armature the active object"
    action = obj.animation_data.action if obj.animation_data else None
    if action is None:
        return f"'{obj.name}' has no action to segment"
    if not any(len(fc.keyframe_points) for fc in all_fcurves(action)):
        return f"Action '{action.name}' has no keyframes"
    first, last = frame_range(action)
    if last - first + 1 < 3:
        return f"Action '{action.name}' is too short ({last - first + 1} frames; 3 needed)"
    return None


class ArmatureActionMixin:
    """Poll and settings shared by the operators that read the action."""

    @classmethod
    def poll(cls, context: bpy.types.Context) -> bool:
        why = problem(context)
        if why:
            cls.poll_message_set(why)
            return False
        return True

    def value(self, context: bpy.types.Context, name: str) -> object:
        """The operator's own value when the caller set it, else the panel's."""
        source = self if self.properties.is_property_set(name) else context.scene.mocapseg
        return getattr(source, name)

    def settings(self, context: bpy.types.Context) -> tuple[core.Settings, dict[str, object]]:
        """The one place an operator's :class:`core.Settings` and reading options are built."""
        fields = {name: self.value(context, name) for name in core.settings.FIELDS}
        return core.Settings(**fields), {name: self.value(context, name) for name in READ_NAMES}

    def detect(self, context: bpy.types.Context) -> core.Segmentation:
        """Segment the active armature, and keep the result for the granularity slider."""
        settings, reading = self.settings(context)
        seg = api.segment(context.active_object, settings, scene=context.scene, **reading)
        live.remember(context.active_object, seg, settings, reading, context.scene)
        return seg


def summary(seg: core.Segmentation) -> str:
    return (
        f"{seg.boundaries.size} boundaries, {seg.components} components "
        f"({seg.explained_variance:.0%} variance), {seg.timings['total']:.2f} s"
    )


class MOCAPSEG_OT_detect_boundaries(
    ArmatureActionMixin, DetectionProperties, GranularityProperties, bpy.types.Operator
):
    """Find motion-primitive boundaries in the active armature's action and mark each with a timeline marker"""

    bl_idname = "mocapseg.detect_boundaries"
    bl_label = "Detect Boundaries"
    bl_options = {"REGISTER", "UNDO"}

    marker_prefix: MARKER_PREFIX

    def execute(self, context: bpy.types.Context) -> set[str]:
        try:
            seg = self.detect(context)
        except ActionError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        try:
            api.write_markers(context.scene, seg, self.value(context, "marker_prefix"), context.active_object)
        except ActionError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        live.show(context, context.active_object, seg)
        self.report({"INFO"}, summary(seg))
        return {"FINISHED"}


class MOCAPSEG_OT_split_action(
    ArmatureActionMixin, DetectionProperties, GranularityProperties, OutputProperties, bpy.types.Operator
):
    """Make one new action per motion primitive, cut at the markers (or at a fresh detection)"""

    bl_idname = "mocapseg.split_action"
    bl_label = "Split Into Actions"
    bl_options = {"REGISTER", "UNDO"}

    cut_at: bpy.props.EnumProperty(
        name="Cut At",
        items=[
            ("MARKERS", "Markers", "Cut at the prefixed markers (detecting first if there are none)"),
            ("DETECT", "Fresh Detection", "Detect boundaries now and cut there, leaving markers alone"),
        ],
        default="MARKERS",
    )

    def execute(self, context: bpy.types.Context) -> set[str]:
        obj = context.active_object
        out = {name: self.value(context, name) for name in OutputProperties.__annotations__}
        try:
            cuts = api.marker_boundaries(context.scene, obj, out["marker_prefix"]) if self.cut_at == "MARKERS" else []
            seg = None
            if not cuts:
                seg = self.detect(context)
                cuts = seg.boundary_frames.tolist()
            wm = context.window_manager
            wm.progress_begin(0, len(cuts) + 1)
            try:
                actions = api.split(
                    obj,
                    cuts,
                    name_template=out["name_template"],
                    start_at_one=out["start_at_one"],
                    nla=out["nla"],
                    progress=lambda done, _total: wm.progress_update(done),
                )
            finally:
                wm.progress_end()
        except ActionError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        if seg is not None:
            live.show(context, obj, seg, len(actions))
        elif context.window_manager.mocapseg_result.armature == obj.name:
            context.window_manager.mocapseg_result.actions = len(actions)
        note = " (the source's name shortened to fit Blender's name limit)" if actions.shortened else ""
        self.report({"INFO"}, f"Made {len(actions)} primitive actions from '{obj.animation_data.action.name}'{note}")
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


class MOCAPSEG_OT_jump_to_frame(bpy.types.Operator):
    """Move the playhead to this primitive's first frame"""

    bl_idname = "mocapseg.jump_to_frame"
    bl_label = "Jump to Primitive"
    bl_options = {"INTERNAL"}

    frame: bpy.props.IntProperty(name="Frame")

    def execute(self, context: bpy.types.Context) -> set[str]:
        context.scene.frame_set(self.frame)
        return {"FINISHED"}


classes = (
    MOCAPSEG_OT_detect_boundaries,
    MOCAPSEG_OT_split_action,
    MOCAPSEG_OT_clear_markers,
    MOCAPSEG_OT_jump_to_frame,
)
register, unregister = bpy.utils.register_classes_factory(classes)
