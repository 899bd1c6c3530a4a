"""The panel's settings and the operators' properties, declared once from :class:`core.Settings`.

Each segmentation property takes its default, range and description from
the ``Settings`` field of the same name, so the panel, the operators and the
engine cannot drift apart.  The reading options (bones, root location, fps)
and the output options belong to the Blender layer and are declared here.
"""

import bpy

from ..core import settings as core_settings
from . import live

#: how the panel shows each choice of the enum fields
LABELS = {
    "method": {"hcc+": "HCC+", "hcc": "HCC (paper)", "velocity": "Velocity", "curvature": "Curvature"},
    "representation": {"quaternion": "Quaternions", "euler": "Euler Angles"},
    "level": {"primitive": "Primitives", "repetition": "Repetitions", "activity": "Activities"},
}


def default(name: str) -> object:
    """The field's default as a Blender property holds it: no merge angle means the default method's own."""
    if name == "merge_angle":
        return core_settings.Settings().angle
    return core_settings.describe(name)["default"]


def _common(name: str) -> dict:
    d = core_settings.describe(name)
    return {"name": d["label"], "description": d["help"], "default": default(name)}


def _enum(name: str, **extra):
    items = [(c, LABELS[name][c], "") for c in core_settings.describe(name)["choices"]]
    return bpy.props.EnumProperty(items=items, **_common(name), **extra)



def _float(name: str, **extra):
    d = core_settings.describe(name)
    return bpy.props.FloatProperty(min=d["low"], max=d["high"], precision=2, **_common(name), **extra)


def _int(name: str):
    d = core_settings.describe(name)
    return bpy.props.IntProperty(min=int(d["low"]), max=int(d["high"]), **_common(name))


class MethodProperties:
    """The operators' method; the panel declares its own (:class:`MocapsegSettings`), which sets the granularity."""

    method: _enum("method")


class DetectionProperties:
    """What decides where the cuts fall, but the method and the granularity (settings group and operators)."""

    pause: _float("pause")
    cutoff_hz: _float("cutoff_hz")
    filter_order: _int("filter_order")
    variance: _float("variance")
    representation: _enum("representation")
    bones: bpy.props.EnumProperty(
        name="Bones",
        description="Read every animated bone, or only the selected pose bones",
        items=[("ALL", "All", ""), ("SELECTED", "Selected", "")],
        default="ALL",
    )
    include_root_location: bpy.props.BoolProperty(
        name="Root Location", description="Add the root bone's location curves to the features", default=False
    )
    fps: bpy.props.FloatProperty(
        name="FPS Override",
        description="Frame rate of the take; 0 uses the scene's (render fps / fps base)",
        default=0.0,
        min=0.0,
        max=10000.0,
    )


class GranularityProperties:
    """The operators' granularity; the panel declares its own (:class:`MocapsegSettings`), which re-cut as they move."""

    merge_angle: _float("merge_angle")
    min_length: _float("min_length")
    level: _enum("level")


MARKER_PREFIX = bpy.props.StringProperty(
    name="Marker Prefix", description="Markers are named with this prefix and a number", default="prim_"
)


class OutputProperties:
    """How markers and primitive actions are named and laid out."""

    marker_prefix: MARKER_PREFIX
    name_template: bpy.props.StringProperty(
        name="Action Names",
        description="Name of each primitive action; fields: {action}, {index} (from 1), {start}, {end}, {kind} "
        "and {repetition} (its number in its bout, 0 when it is not a repetition)",
        default="{action}_prim{index:03d}_k{kind}",
    )
    start_at_one: bpy.props.BoolProperty(
        name="Start at Frame 1",
        description="Move every primitive to start at frame 1 instead of keeping its frames",
        default=False,
    )
    nla: bpy.props.BoolProperty(
        name="NLA Strips",
        description="Also lay the primitives out as strips on a new NLA track (separate clips for glTF / FBX export)",
        default=False,
    )
    in_place: bpy.props.BoolProperty(
        name="In Place",
        description="Take the root's travel out of each loop, so it repeats on the spot as game locomotion cycles "
        "do (the take itself keeps it)",
        default=True,
    )


OUTPUT_NAMES = tuple(OutputProperties.__annotations__)
READ_NAMES = live.READ_NAMES


class MocapsegSettings(DetectionProperties, OutputProperties, bpy.types.PropertyGroup):
    """The panel's settings, saved with the scene; moving the granularity re-cuts the last detection.

    The update callbacks live in :mod:`.live`, imported when this module loads:
    Blender 4.2 crashes on exit when a callback is defined here (or imported lazily).
    """

    method: _enum("method", update=live.method_changed)
    merge_angle: _float("merge_angle", update=live.regranulate)
    min_length: _float("min_length", update=live.regranulate)
    level: _enum("level", update=live.regranulate)


class MocapsegPrimitive(bpy.types.PropertyGroup):
    """One primitive of the last result, for the panel's list."""

    index: bpy.props.IntProperty(name="Index")
    start: bpy.props.IntProperty(name="Start")
    end: bpy.props.IntProperty(name="End")
    strength: bpy.props.FloatProperty(name="Strength", description="Degrees; -1 for the take's own start")
    kind: bpy.props.IntProperty(name="Kind", description="Primitives that look alike share a kind")
    repetition: bpy.props.IntProperty(name="Repetition", description="Its repetition's number in its bout; 0: none")
    loop: bpy.props.BoolProperty(name="Loop", description="Its repetition ends in the pose it started from")


class MocapsegResult(bpy.types.PropertyGroup):
    """What the last Detect or Split found: transient UI state on the window manager, never saved."""

    armature_uid: bpy.props.IntProperty(name="Armature Session ID")
    #: why the granularity slider did not re-cut, or what went wrong when it tried ("" when it did)
    note: bpy.props.StringProperty(name="Note")
    armature: bpy.props.StringProperty(name="Armature")
    action: bpy.props.StringProperty(name="Action")
    method: bpy.props.StringProperty(name="Method")
    level: bpy.props.StringProperty(name="Level")
    repetitions: bpy.props.IntProperty(name="Repetitions")
    loops: bpy.props.IntProperty(name="Loops")
    boundaries: bpy.props.IntProperty(name="Boundaries")
    components: bpy.props.IntProperty(name="Components")
    variance: bpy.props.FloatProperty(name="Variance", subtype="FACTOR")
    seconds: bpy.props.FloatProperty(name="Seconds")
    actions: bpy.props.IntProperty(name="Actions Made")
    primitives: bpy.props.CollectionProperty(type=MocapsegPrimitive)


classes = (MocapsegSettings, MocapsegPrimitive, MocapsegResult)


def register() -> None:
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.Scene.mocapseg = bpy.props.PointerProperty(type=MocapsegSettings)
    bpy.types.WindowManager.mocapseg_result = bpy.props.PointerProperty(type=MocapsegResult)


def unregister() -> None:
    del bpy.types.WindowManager.mocapseg_result
    del bpy.types.Scene.mocapseg
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
