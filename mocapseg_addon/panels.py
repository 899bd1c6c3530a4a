"""The "MoCap Seg" sidebar tab in the 3D Viewport and the Dope Sheet."""

from __future__ import annotations

import bpy

from .parameters import DETECTION, OUTPUT


def draw(layout: bpy.types.UILayout, context: bpy.types.Context) -> None:
    settings = context.scene.mocapseg
    layout.use_property_split = True
    layout.use_property_decorate = False
    col = layout.column()
    for p in DETECTION:
        col.prop(settings, p.name)
    layout.separator()
    col = layout.column()
    for p in OUTPUT:
        col.prop(settings, p.name)
    layout.separator()
    col = layout.column(align=True)
    col.operator("mocapseg.detect_boundaries", icon="MARKER_HLT")
    col.operator("mocapseg.split_action", icon="ACTION")
    col.operator("mocapseg.clear_markers", icon="X")
    if settings.last_summary:
        box = layout.box()
        box.label(text="Last result", icon="INFO")
        for part in settings.last_summary.split(", "):
            box.label(text=part)


class MOCAPSEG_PT_view3d(bpy.types.Panel):
    bl_label = "Motion Primitives"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "MoCap Seg"

    def draw(self, context: bpy.types.Context) -> None:
        draw(self.layout, context)


class MOCAPSEG_PT_dopesheet(bpy.types.Panel):
    bl_label = "Motion Primitives"
    bl_space_type = "DOPESHEET_EDITOR"
    bl_region_type = "UI"
    bl_category = "MoCap Seg"

    def draw(self, context: bpy.types.Context) -> None:
        draw(self.layout, context)


classes = (MOCAPSEG_PT_view3d, MOCAPSEG_PT_dopesheet)
register, unregister = bpy.utils.register_classes_factory(classes)
