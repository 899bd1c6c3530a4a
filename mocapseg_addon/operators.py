"""Operators: translate between the user and :mod:`.api`, report, and change nothing on failure."""

import time

import bpy

from .. import core
from . import api, live, markers
from .action_io import ActionError, all_fcurves, frame_range
from .properties import (
    LABELS,
    MARKER_PREFIX,
    READ_NAMES,
    DetectionProperties,
    GranularityProperties,
    MethodProperties,
    OutputProperties,
)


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


class PanelSettingsMixin:
    """The settings of an operator that segments: its own where the caller set them, else the panel's."""

    def value(self, context: bpy.types.Context, name: str) -> object:
        """The operator's own value when the caller set it, else the panel's."""
        source = self if self.properties.is_property_set(name) else context.scene.mocapseg
        return getattr(source, name)

    def settings(self, context: bpy.types.Context) -> tuple[core.Settings, dict[str, object]]:
        """The one place an operator's :class:`core.Settings` and reading options are built.

        The panel's granularity belongs to the panel's method: an operator
        asked for another method and no angle gets that method's own.
        """
        fields = {name: self.value(context, name) for name in core.settings.FIELDS}
        own_method = fields["method"] != context.scene.mocapseg.method
        if own_method and not self.properties.is_property_set("merge_angle"):
            fields["merge_angle"] = None
        return core.Settings(**fields), {name: self.value(context, name) for name in READ_NAMES}


class ArmatureActionMixin(PanelSettingsMixin):
    """Poll and settings shared by the operators that read the active armature's action."""

    @classmethod
    def poll(cls, context: bpy.types.Context) -> bool:
        why = problem(context)
        if why:
            cls.poll_message_set(why)
            return False
        return True


def summary(seg: core.Segmentation) -> str:
    return (
        f"{seg.boundaries.size} boundaries, {seg.components} components "
        f"({seg.explained_variance:.0%} variance), {seg.timings['total']:.2f} s"
    )


class Stepped:
    """An operator whose work is a generator of ``(done, total)`` steps (``self._run``, set by ``start``).

    From a script, the redo panel or background Blender it runs at once with
    progress in the window manager; from the panel it runs a few steps per
    timer tick with progress in the status bar, and Esc closes the generator
    between two steps (which undoes whatever it made) and cancels.
    """

    #: the status-bar text while running, with ``{done}`` and ``{total}``
    status = ""
    #: reported when Esc cancels
    cancelled = ""

    def start(self, context: bpy.types.Context) -> None:
        raise NotImplementedError

    def finish(self, context: bpy.types.Context, result) -> set[str]:
        raise NotImplementedError

    def step(self, budget_s: float):
        """Run steps for about ``budget_s`` seconds; the generator's value when it is done, else None."""
        deadline = time.perf_counter() + budget_s
        try:
            while time.perf_counter() < deadline:
                self._done, self._total = next(self._run)
        except StopIteration as finished:
            return finished.value
        return None

    def execute(self, context: bpy.types.Context) -> set[str]:
        wm = context.window_manager
        try:
            self.start(context)
            wm.progress_begin(0, self._total)
            try:
                result = None
                while result is None:
                    result = self.step(0.1)
                    wm.progress_update(self._done)
            finally:
                wm.progress_end()
            return self.finish(context, result)
        except ActionError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}

    def invoke(self, context: bpy.types.Context, event: bpy.types.Event) -> set[str]:
        if context.window is None:
            return self.execute(context)
        try:
            self.start(context)
        except ActionError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        wm = context.window_manager
        wm.progress_begin(0, self._total)
        self._timer = wm.event_timer_add(0.001, window=context.window)
        wm.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def modal(self, context: bpy.types.Context, event: bpy.types.Event) -> set[str]:
        if event.type in {"ESC", "RIGHTMOUSE"}:
            self._run.close()
            self.end(context)
            self.report({"WARNING"}, self.cancelled)
            return {"CANCELLED"}
        if event.type != "TIMER":
            return {"RUNNING_MODAL"}
        try:
            result = self.step(0.05)
            context.window_manager.progress_update(self._done)
            context.workspace.status_text_set(self.status.format(done=self._done, total=self._total))
            if result is None:
                return {"RUNNING_MODAL"}
            self.end(context)
            return self.finish(context, result)
        except ActionError as exc:
            self.end(context)
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}

    def end(self, context: bpy.types.Context) -> None:
        if getattr(self, "_timer", None) is None:
            return
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        self._timer = None
        wm.progress_end()
        context.workspace.status_text_set(None)


class MOCAPSEG_OT_detect_boundaries(
    ArmatureActionMixin, Stepped, MethodProperties, DetectionProperties, GranularityProperties, bpy.types.Operator
):
    """Find motion-primitive boundaries in the active armature's action and mark each with a timeline marker"""

    bl_idname = "mocapseg.detect_boundaries"
    bl_label = "Detect Boundaries"
    bl_options = {"REGISTER", "UNDO"}

    marker_prefix: MARKER_PREFIX

    status = "Detecting: {done} of {total} steps (Esc to cancel)"
    cancelled = "Detect cancelled: nothing was changed"

    def start(self, context: bpy.types.Context) -> None:
        """Bone by bone, then the segmentation; the markers are written only when it is all done."""
        self._settings, self._reading = self.settings(context)
        self._run = api.segment_steps(context.active_object, self._settings, scene=context.scene, **self._reading)
        self._done, self._total = 0, 1

    def finish(self, context: bpy.types.Context, seg: core.Segmentation) -> set[str]:
        obj = context.active_object
        live.remember(obj, seg, self._settings, self._reading, context.scene)
        api.write_markers(context.scene, seg, self.value(context, "marker_prefix"), obj)
        live.show(context, obj, seg)
        self.report({"INFO"}, summary(seg))
        return {"FINISHED"}


class MOCAPSEG_OT_split_action(
    ArmatureActionMixin,
    Stepped,
    MethodProperties,
    DetectionProperties,
    GranularityProperties,
    OutputProperties,
    bpy.types.Operator,
):
    """Make one new action per motion primitive, cut at the markers (or at a fresh detection)"""

    bl_idname = "mocapseg.split_action"
    bl_label = "Split Into Actions"
    bl_options = {"REGISTER", "UNDO"}

    cut_at: bpy.props.EnumProperty(
        name="Split At",
        items=[
            ("MARKERS", "Markers", "Cut at the prefixed markers (detecting first if there are none)"),
            ("DETECT", "Fresh Detection", "Detect boundaries now and cut there, leaving markers alone"),
        ],
        default="MARKERS",
    )

    status = "Splitting: {done} of {total} steps (Esc to cancel)"
    cancelled = "Split cancelled: nothing was made"

    def start(self, context: bpy.types.Context) -> None:
        """The split as steps (see ``split.steps``), after a detection in steps when there is nothing to cut
        at; the first step taken, so a problem is reported before anything runs."""
        obj = context.active_object
        out = {name: self.value(context, name) for name in OutputProperties.__annotations__}
        options = {name: out[name] for name in ("name_template", "start_at_one", "nla", "in_place")}
        cuts = api.marker_boundaries(context.scene, obj, out["marker_prefix"]) if self.cut_at == "MARKERS" else []
        self._seg = self._recut = None
        if cuts:
            self._run = self.split_at_markers(context, obj, cuts, options)
        else:
            self._run = self.detect_then_split(context, options)
        self._done, self._total = next(self._run)

    def split_at_markers(self, context: bpy.types.Context, obj: bpy.types.Object, cuts: list[int],
                         options: dict[str, object]):  # fmt: skip
        """The split at the take's markers, at the level asked for (*Cut At*, or the operator's own).

        Markers as Detect left them are its detection, which names each piece's kind and makes its loops
        cyclic; made at another level, they are that detection re-cut at the level asked (the markers rewritten
        when the split is done).  Markers the user edited keep the kinds of the pieces they leave whole, and
        are refused when they were made at another level than the one asked."""
        asked = self.value(context, "level")
        marked = markers.level_of(context.scene, markers.take_of(obj))
        exact = live.detection_at(obj, cuts)
        if marked is not None and marked != asked:
            if exact is None:
                raise ActionError(
                    f"the markers of '{obj.name}' are cuts at {LABELS['level'][marked]} (since edited, or from a "
                    f"Detect of an earlier session) and Split was asked for {LABELS['level'][asked]}: run Detect, "
                    f"or set Cut At to {LABELS['level'][marked]} to split at these markers"
                )
            exact = self._recut = exact.at(level=asked)
        if exact is not None:
            return (yield from api.split_steps(obj, exact, **options))
        kept = live.playing(obj)
        kinds_from = kept if kept is not None and marked in (None, kept.level) else None
        return (yield from api.split_steps(obj, cuts, kinds_from=kinds_from, **options))

    def detect_then_split(self, context: bpy.types.Context, options: dict[str, object]):
        """A fresh detection's steps, then the split's at its boundaries (kept for the panel only at the end)."""
        self._settings, self._reading = self.settings(context)
        obj = context.active_object
        seg = yield from api.segment_steps(obj, self._settings, scene=context.scene, **self._reading)
        self._seg = seg
        return (yield from api.split_steps(obj, seg, **options))

    def finish(self, context: bpy.types.Context, actions) -> set[str]:
        obj = context.active_object
        note = ""
        if self._recut is not None:  # the take's markers and list now say the level it was split at
            api.write_markers(context.scene, self._recut, self.value(context, "marker_prefix"), obj)
            live.replace(obj, self._recut)
            live.show(context, obj, self._recut, len(actions))
            note = f" at {LABELS['level'][self._recut.level]} (its markers rewritten at that level)"
        elif self._seg is not None:  # shown, but not kept for the slider: it made no markers to re-cut
            live.show(context, obj, self._seg, len(actions))
        elif context.window_manager.mocapseg_result.armature_uid == obj.session_uid:
            context.window_manager.mocapseg_result.actions = len(actions)
        note += " (the source's name shortened to fit Blender's name limit)" if actions.shortened else ""
        self.report({"INFO"}, f"Made {len(actions)} actions from '{obj.animation_data.action.name}'{note}")
        return {"FINISHED"}


class MOCAPSEG_OT_clear_markers(bpy.types.Operator):
    """Remove the timeline markers mocapseg made, and no others"""

    bl_idname = "mocapseg.clear_markers"
    bl_label = "Clear Markers"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context: bpy.types.Context) -> bool:
        if not markers.has_markers(context.scene):
            cls.poll_message_set("There are no mocapseg markers in this scene")
            return False
        return True

    def execute(self, context: bpy.types.Context) -> set[str]:
        removed = api.clear_markers(context.scene)
        live.forget()
        self.report({"INFO"}, f"Removed {removed} markers")
        return {"FINISHED"}


class MOCAPSEG_OT_group_takes(
    PanelSettingsMixin, MethodProperties, DetectionProperties, GranularityProperties, bpy.types.Operator
):
    """Give the primitives of every selected armature one set of kinds (a library across takes), and name
    their markers by it"""

    bl_idname = "mocapseg.group_takes"
    bl_label = "Group Takes"
    bl_options = {"REGISTER", "UNDO"}

    marker_prefix: MARKER_PREFIX

    @classmethod
    def poll(cls, context: bpy.types.Context) -> bool:
        if not any(o.type == "ARMATURE" for o in context.selected_objects):
            cls.poll_message_set("Select the armatures whose takes to group")
            return False
        return True

    def execute(self, context: bpy.types.Context) -> set[str]:
        objs = sorted((o for o in context.selected_objects if o.type == "ARMATURE"), key=lambda o: o.name)
        try:
            settings, reading = self.settings(context)
            segs = api.group(objs, settings, scene=context.scene, **reading)
            prefix = self.value(context, "marker_prefix")
            for seg in segs:  # every take's names checked before any take's markers change
                markers.check_names(prefix, api.marker_labels(seg), api.FIRST_MARKER)
            for obj, seg in zip(objs, segs, strict=True):
                api.write_markers(context.scene, seg, prefix, obj)
                live.remember(obj, seg, settings, reading, context.scene)
        except ActionError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        active = context.active_object if context.active_object in objs else objs[0]
        live.show(context, active, segs[objs.index(active)])
        kinds = len({k for seg in segs for k in seg.kinds.tolist()})
        self.report({"INFO"}, f"{len(objs)} takes, {sum(len(s.kinds) for s in segs)} primitives, {kinds} kinds")
        return {"FINISHED"}


class MOCAPSEG_OT_select_kind(bpy.types.Operator):
    """Select the markers of this kind's primitives (and no others)"""

    bl_idname = "mocapseg.select_kind"
    bl_label = "Select Kind"
    bl_options = {"INTERNAL", "UNDO"}

    kind: bpy.props.IntProperty(name="Kind")

    def execute(self, context: bpy.types.Context) -> set[str]:
        result = context.window_manager.mocapseg_result
        frames = {p.start for p in result.primitives if p.kind == self.kind and p.index > 1}
        prefix = context.scene.mocapseg.marker_prefix
        for marker in context.scene.timeline_markers:
            marker.select = marker.frame in frames and marker.name.startswith(prefix)
        self.report({"INFO"}, f"Kind {self.kind}: {len(frames)} markers")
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
    MOCAPSEG_OT_group_takes,
    MOCAPSEG_OT_select_kind,
    MOCAPSEG_OT_jump_to_frame,
)
register, unregister = bpy.utils.register_classes_factory(classes)
