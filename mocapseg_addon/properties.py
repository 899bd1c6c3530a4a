"""Scene settings behind the panel, built from :mod:`.parameters`."""

from __future__ import annotations

import bpy

from .parameters import ALL, DETECTION, OUTPUT, Parameter


def bpy_property(p: Parameter):
    """The bpy property for one parameter (enum, bool, int, float or string by its default)."""
    if p.choices:
        items = [(c, label, "") for c, label in zip(p.choices, p.labels or p.choices, strict=True)]
        return bpy.props.EnumProperty(name=p.label, description=p.help, items=items, default=p.default)
    if isinstance(p.default, bool):
        return bpy.props.BoolProperty(name=p.label, description=p.help, default=p.default)
    if isinstance(p.default, int):
        return bpy.props.IntProperty(
            name=p.label, description=p.help, default=p.default, min=int(p.minimum), max=int(p.maximum)
        )
    if isinstance(p.default, float):
        return bpy.props.FloatProperty(
            name=p.label, description=p.help, default=p.default, min=p.minimum, max=p.maximum, precision=2
        )
    return bpy.props.StringProperty(name=p.label, description=p.help, default=p.default)


def annotations(parameters: tuple[Parameter, ...]) -> dict[str, object]:
    return {p.name: bpy_property(p) for p in parameters}


class MocapsegSettings(bpy.types.PropertyGroup):
    """The panel's parameters and a summary of the last detection."""

    __annotations__ = {
        **annotations(ALL),
        "last_summary": bpy.props.StringProperty(name="Last Result", default=""),
    }


def detection_operator_properties() -> dict[str, object]:
    return annotations(DETECTION)


def output_operator_properties() -> dict[str, object]:
    return annotations(OUTPUT)


classes = (MocapsegSettings,)


def register() -> None:
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.Scene.mocapseg = bpy.props.PointerProperty(type=MocapsegSettings)


def unregister() -> None:
    del bpy.types.Scene.mocapseg
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
