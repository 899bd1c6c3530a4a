"""Every user-facing parameter, defined once for the panel, the operators and the batch script.

No bpy here: the batch script's argument parser reads this table too.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..core import METHODS
from ..core.features import REPRESENTATIONS


@dataclass(frozen=True)
class Parameter:
    name: str
    default: Any
    label: str
    help: str
    choices: tuple[str, ...] = ()
    labels: tuple[str, ...] = ()  # how the panel shows each choice
    minimum: float | None = None
    maximum: float | None = None


#: parameters of detection, in panel order
DETECTION = (
    Parameter(
        "cutoff_hz",
        3.0,
        "Cutoff (Hz)",
        "Low-pass cutoff of the zero-phase Butterworth filter. The paper's normalised 0.1 is 3 Hz at 60 fps",
        minimum=0.01,
        maximum=1000.0,
    ),
    Parameter(
        "filter_order", 5, "Filter Order", "Butterworth order (applied forwards and backwards)", minimum=1, maximum=12
    ),
    Parameter(
        "variance",
        0.8,
        "Variance Kept",
        "Keep the fewest principal components whose cumulative variance reaches this share",
        minimum=0.05,
        maximum=1.0,
    ),
    Parameter(
        "method",
        "hcc",
        "Method",
        "HCC: the paper's hierarchical cosine clustering. HCC+: HCC that also cuts at bends and holds. "
        "Velocity and Curvature: the paper's baselines",
        choices=METHODS,
        labels=tuple({"hcc": "HCC (paper)", "hcc+": "HCC+"}.get(m, m.title()) for m in METHODS),
    ),
    Parameter(
        "representation",
        "quaternion",
        "Features",
        "Rotations as sign-continuous quaternions (robust to Euler wraps and flips) "
        "or as the raw unwrapped Euler angles",
        choices=REPRESENTATIONS,
        labels=tuple({"quaternion": "Quaternions", "euler": "Euler Angles"}[r] for r in REPRESENTATIONS),
    ),
    Parameter(
        "bones",
        "ALL",
        "Bones",
        "Read every animated bone, or only the selected pose bones",
        choices=("ALL", "SELECTED"),
    ),
    Parameter("include_root_location", False, "Root Location", "Add the root bone's location curves to the features"),
    Parameter(
        "fps",
        0.0,
        "FPS Override",
        "Frame rate of the take; 0 uses the scene's (render fps / fps base)",
        minimum=0.0,
        maximum=10000.0,
    ),
)

#: parameters of writing markers and splitting
OUTPUT = (
    Parameter("marker_prefix", "prim_", "Marker Prefix", "Markers are named with this prefix and a number"),
    Parameter(
        "name_template",
        "{action}_prim{index:03d}",
        "Action Names",
        "Name of each primitive action; fields: {action}, {index} (from 1), {start}, {end}",
    ),
    Parameter(
        "start_at_one",
        False,
        "Start at Frame 1",
        "Move every primitive to start at frame 1 instead of keeping its frames",
    ),
    Parameter(
        "nla",
        False,
        "NLA Strips",
        "Also lay the primitives out as strips on a new NLA track (separate clips for glTF / FBX export)",
    ),
)

ALL = DETECTION + OUTPUT
DEFAULTS = {p.name: p.default for p in ALL}
DETECTION_NAMES = tuple(p.name for p in DETECTION)
