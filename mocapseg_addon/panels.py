"""The "MoCap Seg" sidebar tab in the 3D Viewport and the Dope Sheet."""

from __future__ import annotations

import textwrap

import bpy

#: what the list of segments is called at each level
NOUNS = {"primitive": "Primitives", "repetition": "Repetitions and Movements", "activity": "Activities"}
DETECTION = ("method", "merge_angle", "min_length", "pause", "level", "cutoff_hz", "filter_order", "variance",
             "representation")  # fmt: skip
READING = ("bones", "include_root_location", "fps")
OUTPUT = ("marker_prefix", "name_template", "start_at_one", "nla", "in_place")
#: characters per line of the panel's note
NOTE_WIDTH = 44
#: primitives listed in the panel (the markers show them all)
LISTED = 200


class MocapsegPanel:
    """One panel, drawn the same in both editors: detection, output, the buttons and the last result."""

    bl_label = "Motion Primitives"
    bl_region_type = "UI"
    bl_category = "MoCap Seg"

    def draw(self, context: bpy.types.Context) -> None:
        settings = context.scene.mocapseg
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        for idname, title, names in (("detection", "Detection", DETECTION + READING), ("output", "Output", OUTPUT)):
            header, body = layout.panel(f"mocapseg_{idname}_{self.bl_space_type.lower()}")
            header.label(text=title)
            if body:
                for name in names:
                    body.prop(settings, name)
        col = layout.column(align=True)
        col.operator("mocapseg.detect_boundaries", icon="MARKER_HLT")
        col.prop(settings, "level", text="Cut At", expand=True)
        col.operator("mocapseg.split_action", icon="ACTION")
        col.operator("mocapseg.group_takes", icon="GROUP")
        col.operator("mocapseg.clear_markers", icon="X")
        result = context.window_manager.mocapseg_result
        if result.note:  # why the granularity slider changed nothing, wrapped to the sidebar's width
            col = layout.column(align=True)
            for i, line in enumerate(textwrap.wrap(result.note, NOTE_WIDTH)):
                col.label(text=line, icon="ERROR" if i == 0 else "BLANK1")
        if result.armature:
            box = layout.box()
            box.label(text=f"{result.armature}: {result.action}", icon="INFO")
            box.label(text=f"{result.boundaries} boundaries ({result.method}), {result.seconds:.2f} s")
            if result.repetitions:
                loops = f", {result.loops} loops" if result.level == "repetition" else ""
                box.label(text=f"{result.repetitions} repetitions{loops}")
            box.label(text=f"{result.components} components, {result.variance:.0%} variance")
            if result.actions:
                box.label(text=f"{result.actions} primitive actions made")
            header, body = layout.panel(f"mocapseg_primitives_{self.bl_space_type.lower()}", default_closed=True)
            noun = NOUNS.get(result.level, "Primitives")
            header.label(text=f"{noun} ({len(result.primitives)})")
            if body:
                self.draw_primitives(body, result, context.scene)

    @staticmethod
    def draw_primitives(layout: bpy.types.UILayout, result, scene: bpy.types.Scene) -> None:
        """One row per primitive: start frame (click to jump there), end, length, strength of its first cut,
        its kind (click to select the markers of that kind), its repetition and whether that is a loop."""
        fps = scene.render.fps / scene.render.fps_base
        prefix = scene.mocapseg.marker_prefix
        col = layout.column(align=True)
        for item in result.primitives[:LISTED]:
            row = col.row(align=True)
            name = "start" if item.index == 1 else f"{prefix}{item.index:03d}"
            row.operator("mocapseg.jump_to_frame", text=f"{name}  {item.start}").frame = item.start
            row.label(text=f"to {item.end}, {(item.end - item.start) / fps:.2f} s")
            row.label(text="" if item.strength < 0 else f"{item.strength:.0f}°")
            row.operator("mocapseg.select_kind", text=f"k{item.kind}").kind = item.kind
            icon = "FILE_REFRESH" if item.loop else "NONE"
            row.label(text=f"r{item.repetition}" if item.repetition else "", icon=icon)
        if len(result.primitives) > LISTED:
            col.label(text=f"… and {len(result.primitives) - LISTED} more")


class MOCAPSEG_PT_view3d(MocapsegPanel, bpy.types.Panel):
    bl_space_type = "VIEW_3D"


class MOCAPSEG_PT_dopesheet(MocapsegPanel, bpy.types.Panel):
    bl_space_type = "DOPESHEET_EDITOR"


classes = (MOCAPSEG_PT_view3d, MOCAPSEG_PT_dopesheet)
register, unregister = bpy.utils.register_classes_factory(classes)
