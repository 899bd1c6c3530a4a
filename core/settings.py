"""Every segmentation parameter, written once: name, default, range and a one-line description.

The Blender properties, the batch script's options and :func:`core.segment`
all read :class:`Settings`, so a name or a default cannot drift between them.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .features import REPRESENTATIONS

#: every accepted ``method`` name
METHODS: tuple[str, ...] = ("hcc+", "hcc", "velocity", "curvature")
#: where the cuts fall: between primitives, where each repetition of a repeated pattern starts, or where one
#: activity gives way to another
LEVELS: tuple[str, ...] = ("primitive", "repetition", "activity")
#: each method's merge angle when none is given: the paper's right angle for HCC; for HCC+ the angle
#: chosen with its constants (bench/tune_hccplus.py); the baselines have no hierarchy to merge
DEFAULT_MERGE_ANGLE: dict[str, float] = {"hcc+": 30.0, "hcc": 90.0, "velocity": 90.0, "curvature": 90.0}
#: HCC+'s pause (seconds between the end of one movement and the start of the next, each where its speed is a
#: tenth of its peak): a rest this long or longer is cut at both ends, a shorter one once.  Chosen on subject 1
#: of the pick-and-place labels, among the lengths that keep every synthetic tuning regime at 0.90 or more
#: (0.35 s scores subject 1 best, 0.721, but a regime falls to 0.845, at 0.4 s to 0.897 and at 0.5 s to 0.879;
#: 0.45 s: subject 1 0.698, every regime 0.929 or more).  Subject 2, out of sample, scores 0.734 there, and is
#: met near 0.55 s (0.784): that person marks a pause once, inside it (bench/pauses.py, ``pause_table``)
DEFAULT_PAUSE_S = 0.45


def _param(default: Any, label: str, help: str, *, low: float | None = None, high: float | None = None,
           choices: tuple[str, ...] = ()) -> Any:  # fmt: skip
    return field(default=default, metadata={"label": label, "help": help, "low": low, "high": high, "choices": choices})


@dataclass(frozen=True)
class Settings:
    """How a take is segmented.  Construct with keywords; every value is checked."""

    method: str = _param(
        "hcc+",
        "Method",
        "hcc+: the paper's hierarchy over where the body rests or slows down (best on real labels); "
        "hcc: the paper's hierarchical cosine clustering, exact; velocity and curvature: the paper's baselines",
        choices=METHODS,
    )
    cutoff_hz: float = _param(
        3.0, "Cutoff (Hz)", "Low-pass cutoff of the zero-phase Butterworth filter (the paper's 0.1 is 3 Hz at 60 fps)",
        low=0.01, high=1000.0,
    )  # fmt: skip
    filter_order: int = _param(5, "Filter Order", "Butterworth order, applied forwards and backwards", low=1, high=12)
    variance: float = _param(
        0.8, "Variance Kept", "Keep the fewest principal components whose cumulative variance reaches this share",
        low=0.05, high=1.0,
    )  # fmt: skip
    merge_angle: float | None = _param(
        None, "Granularity (°)", "Cuts weaker than this go; smaller gives more cuts. Below 90: neighbouring "
        "primitives merge while they turn by at most this angle. HCC+ from 90 to 180: every slowing is gone and the "
        "rests go, shortest first, until only the take's longest is left. None: the method's own (HCC 90, the "
        "paper; HCC+ 30). HCC and HCC+ only",
        low=0.0, high=180.0,
    )  # fmt: skip
    min_length: float = _param(
        0.0, "Minimum Length (s)", "While a primitive is shorter than this, its weaker end boundary is removed",
        low=0.0, high=60.0,
    )  # fmt: skip
    pause: float = _param(
        DEFAULT_PAUSE_S, "Pause (s)", "HCC+: a rest at least this long between two movements is cut at both "
        "ends (a pause is a piece of its own), a shorter one once, in its middle. People differ: some mark a "
        "pause at both ends (the default), others once inside it (about 0.55 s reads them)",
        low=0.0, high=60.0,
    )  # fmt: skip
    level: str = _param(
        "primitive",
        "Cut At",
        "primitive: a cut between every two primitives; repetition: a cut where each repetition of a repeated "
        "pattern of primitive kinds starts and where the last one ends, and at the rests between other movements "
        "(strokes in blocks that repeat, a slice of bread's, a block at a time; each stroke at a granularity finer "
        "than the method's own); "
        "activity: a cut where one activity (a bout of one movement, a stretch of another) gives way to the next",
        choices=LEVELS,
    )
    representation: str = _param(
        "quaternion",
        "Features",
        "Rotations as sign-continuous quaternions (robust to Euler wraps and flips) or as raw unwrapped Euler angles",
        choices=REPRESENTATIONS,
    )

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value, meta = getattr(self, f.name), f.metadata
            if meta["choices"]:
                if value not in meta["choices"]:
                    raise ValueError(f"unknown {f.name} {value!r}; expected one of {', '.join(meta['choices'])}")
                continue
            if value is None and f.default is None:
                continue
            kind = int if f.type == "int" else float
            if isinstance(value, bool) or not isinstance(value, int | float) or (kind is int and value != int(value)):
                raise ValueError(f"{f.name} must be {'an integer' if kind is int else 'a number'}, got {value!r}")
            if not math.isfinite(value) or not meta["low"] <= value <= meta["high"]:
                raise ValueError(f"{f.name} must lie between {meta['low']:g} and {meta['high']:g}, got {value!r}")
            object.__setattr__(self, f.name, kind(value))

    @property
    def angle(self) -> float:
        """The merge angle in use: ``merge_angle``, or the method's own when it is None."""
        return DEFAULT_MERGE_ANGLE[self.method] if self.merge_angle is None else self.merge_angle

    @property
    def threshold(self) -> float:
        """The merge angle in use as the cosine distance HCC compares with: ``1 - cos(angle)``, exactly 1 at 90."""
        return threshold(self.angle)

    def replace(self, **changes: Any) -> Settings:
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


def threshold(angle: float) -> float:
    """``1 - cos(angle)`` for an angle in degrees, written as ``1 - sin(90 - angle)`` so 90 gives exactly 1."""
    return 1.0 - math.sin(math.radians(90.0 - angle))


def angle(distance: float | np.ndarray) -> np.ndarray:
    """The inverse of :func:`threshold`: degrees from cosine distances (numbers or arrays)."""
    return 90.0 - np.degrees(np.arcsin(np.clip(1.0 - np.asarray(distance, dtype=float), -1.0, 1.0)))


def describe(name: str) -> dict[str, Any]:
    """Default, label, help text, range and choices of one field, for the Blender and command-line layers."""
    f = {f.name: f for f in dataclasses.fields(Settings)}[name]
    return {"default": f.default, **f.metadata}


FIELDS: tuple[str, ...] = tuple(f.name for f in dataclasses.fields(Settings))
