"""One action per primitive, each a copy of the source action trimmed to its frames.

A copy keeps everything Blender keeps on an action and its F-curves
(modifiers, mute, lock, groups, colours, extrapolation, slots, curves that
animate no bone); the keys are then rewritten with every attribute they had
(interpolation, easing, amplitude, back, period, handle types, keyframe
type, and the handles wherever they shape the curve: :class:`.action_io.Keys`).
The source is copied once, emptied of keys, and that template is copied per
primitive, so a split costs the keys it writes.
"""

import itertools
from collections.abc import Generator, Sequence

import bpy

from . import action_io
from .action_io import ActionError
from .markers import ID_NAME_LIMIT as NAME_LIMIT

#: ID property on each primitive action: the name of the action it was cut from, when it was cut (for people
#: and scripts reading the file; the identity is the pointer :data:`SOURCE_POINTER`)
SOURCE_KEY = "mocapseg_source"
#: ID property on each primitive action pointing at the action it was cut from: survives renames and saving
SOURCE_POINTER = "mocapseg_source_action"
#: bytes an NLA track's name may hold
TRACK_NAME_LIMIT = 63


def _fit(text: str, limit: int) -> str:
    """``text`` cut to at most ``limit`` bytes of UTF-8, never inside a character."""
    return text.encode()[: max(limit, 0)].decode(errors="ignore")


#: what a piece is when the cuts come without a detection (markers of no kept Detect): no kind known
UNKNOWN = {"kind": "x", "repetition": 0, "loop": False}


def names(template: str, action: str, pieces: Sequence[tuple[int, int]],
          about: Sequence[dict]) -> tuple[list[str], bool]:  # fmt: skip
    """The primitives' names, and whether the action's name had to be shortened for them to fit.

    When a name would pass Blender's limit, the ``{action}`` part is
    shortened (the index and the rest of the template survive); a template
    that is too long by itself is refused.
    """

    def render(base: str) -> list[str]:
        return [template.format(action=base, index=i, start=a, end=b, kind=x["kind"], repetition=x["repetition"])
                for i, ((a, b), x) in enumerate(zip(pieces, about, strict=True), start=1)]  # fmt: skip

    try:
        made = render(action)
    except (KeyError, IndexError, ValueError) as exc:
        raise ActionError(f"action name template {template!r} is not valid: {exc}") from None
    longest = max(len(n.encode()) for n in made)
    if longest <= NAME_LIMIT:
        if len(set(made)) < len(made):
            raise ActionError(f"action name template {template!r} gives several primitives the same name")
        return made, False
    base = _fit(action, len(action.encode()) - (longest - NAME_LIMIT))
    made = render(base)
    if not base or max(len(n.encode()) for n in made) > NAME_LIMIT or len(set(made)) < len(made):
        raise ActionError(f"action name template {template!r} makes names longer than Blender's {NAME_LIMIT} bytes")
    return made, True


def pieces(frames: Sequence[int], first: int, last: int) -> list[tuple[int, int]]:
    """The ``(start, end)`` frames of the pieces ``frames`` cut ``first``..``last`` into (neighbours share a frame)."""
    return list(itertools.pairwise([first, *sorted({int(f) for f in frames if first < f < last}), last]))


class Primitives(list):
    """The primitive actions made, and whether their names had to be shortened to fit."""

    shortened: bool = False


def made_from(source: bpy.types.Action) -> list[bpy.types.Action]:
    """The primitives split from ``source`` (by identity: whatever either is called now)."""
    return [a for a in bpy.data.actions if a.get(SOURCE_POINTER) == source and a != source]


def _earlier(obj: bpy.types.Object, source: bpy.types.Action) -> tuple[list, list]:
    """The primitives an earlier split made from ``source``, and this armature's NLA tracks that hold only them."""
    actions = made_from(source)
    tracks = [t for t in obj.animation_data.nla_tracks
              if len(t.strips) and all(s.action is not None and s.action in actions for s in t.strips)]  # fmt: skip
    return actions, tracks


def _root_locations(obj: bpy.types.Object) -> set[str]:
    """The data paths of the location of ``obj``'s root bones (those with no parent)."""
    return {f'pose.bones["{bpy.utils.escape_identifier(b.name)}"].location' for b in obj.data.bones if b.parent is None}


def steps(
    obj: bpy.types.Object,
    frames: Sequence[int],
    *,
    first: int,
    last: int,
    name_template: str,
    start_at_one: bool,
    nla: bool,
    about: Sequence[dict] | None = None,
    in_place: bool = True,
) -> Generator[tuple[int, int], None, Primitives]:
    """Make the primitives of ``obj``'s action between ``first`` and ``last``, cut at ``frames``, in steps.

    ``about``: per piece its ``kind``, ``repetition`` (for the names) and whether it is a ``loop``: a loop
    becomes a cyclic action over its own frames (``use_frame_range``, ``use_cyclic``), so it plays seamlessly
    on an NLA strip and in engines that loop clips.  ``in_place``: a loop's root bones also have their travel
    over it taken out of their location curves (:func:`action_io.in_place`), so it repeats on the spot; the
    source keeps it.  Without ``about`` (cuts that come from markers alone) the kind
    is ``x`` and nothing is cyclic.

    Yields ``(done, total)`` after reading each F-curve and after each
    primitive, and returns the primitives.  A split of the same source made
    earlier is replaced when this one finishes; closed before that
    (cancelled), it removes what it made and leaves the earlier split as it
    was.  The source itself is never touched.
    """
    source = obj.animation_data.action
    spans_cut = pieces(frames, first, last)
    cuts = [a for a, _ in spans_cut[1:]]
    if about is None or len(about) != len(spans_cut):
        about = [UNKNOWN] * len(spans_cut)
    primitive_names, shortened = names(name_template, source.name, spans_cut, about)
    curves = action_io.all_fcurves(source)
    if not any(len(fc.keyframe_points) for fc in curves):
        raise ActionError(f"action '{source.name}' has no keyframes to split")
    total = len(curves) + len(spans_cut)
    keys = []
    for fc in curves:
        keys.append(action_io.Keys.read(fc))
        yield len(keys), total
    edges = [first, *cuts, last]
    spans = [k.spans(edges) if len(k) else [] for k in keys]
    # the curve's values at the cuts, for the keys added where no key sits on one
    values = [action_io.cut_values(fc, edges) if not all(on for *_, on in span) else [0.0] * len(edges)
              for fc, span in zip(curves, spans)]  # fmt: skip
    track_name = _fit(source.name, TRACK_NAME_LIMIT - len(" primitives")) + " primitives"
    old_actions, old_tracks = _earlier(obj, source)
    old_names = [a.name for a in old_actions]
    for i, action in enumerate(old_actions):  # out of the way of the new names until this split is done
        action.name = f"mocapseg-replaced-{i}"
    slot = obj.animation_data.action_slot if action_io.SLOTTED else None
    slot_id = slot.identifier if slot is not None else None
    roots = _root_locations(obj) if in_place else set()
    template = source.copy()
    made = Primitives()
    made.shortened = shortened
    done = False
    try:
        template_curves = action_io.all_fcurves(template)
        for fc in template_curves:
            fc.keyframe_points.clear()
        fresh = action_io.fresh_key(template_curves[0]) if template_curves else None
        as_added = [k.as_added(fresh) if fresh else frozenset() for k in keys]  # once per curve, not per piece
        for i, (name, (a, b)) in enumerate(zip(primitive_names, spans_cut)):
            action = template.copy()
            action.name = name
            action.use_fake_user = True
            action[SOURCE_KEY] = source.name
            action[SOURCE_POINTER] = source
            shift = 1 - a if start_at_one else 0
            for fc, k, v, added, span in zip(action_io.all_fcurves(action), keys, values, as_added, spans):
                if len(k):
                    action_io.write_range(fc, k, span[i], a, b, shift, (v[i], v[i + 1]), added)
            if about[i]["loop"]:
                for fc in action_io.all_fcurves(action):
                    if fc.data_path in roots:  # In Place: the root's travel over the loop taken out
                        action_io.in_place(fc)
                action.use_frame_range = True
                action.frame_start, action.frame_end = a + shift, b + shift
                action.use_cyclic = True
            made.append(action)
            yield len(curves) + len(made), total
        for track in old_tracks:
            obj.animation_data.nla_tracks.remove(track)
        for action in old_actions:
            bpy.data.actions.remove(action)
        if nla:
            track = obj.animation_data.nla_tracks.new()
            track.name = track_name
            for action, (a, _) in zip(made, spans_cut):
                strip = track.strips.new(action.name, int(a), action)
                if slot_id is not None and hasattr(strip, "action_slot"):
                    strip.action_slot = next(s for s in action.slots if s.identifier == slot_id)
        done = True
        return made
    finally:
        bpy.data.actions.remove(template)
        if not done:  # cancelled or failed: nothing half made stays, the earlier split comes back
            for action in made:
                bpy.data.actions.remove(action)
            for action, name in zip(old_actions, old_names):
                action.name = name
