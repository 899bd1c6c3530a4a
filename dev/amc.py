"""A small AMC reader and the exercise labels beside it (bench/data/cmu_exercises), for the activity benches.

An AMC file holds each bone's angles frame by frame; the skeleton file (ASF)
that names their axes is not shipped, and the angles alone are enough to
segment.  Each bone's channels are read as an XYZ Euler rotation (X applied
first, as CMU's own conversion to BVH composes them), a missing axis held at
zero, so the features are the ones a BVH of the same take would give.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import signal

from ..core import features, mirror

DATA = Path(__file__).resolve().parent.parent / "bench" / "data" / "cmu_exercises"
#: the labels' names, 1-based as in the files (SOURCES.md)
EXERCISES = (
    "jumping jacks", "jog", "squat", "knee raise", "arm circle", "twist", "side reach", "box", "up-down",
    "toe touch (one hand)", "side bend", "toe touch (two hands)",
)  # fmt: skip
#: one label per this many frames (the labels are at 10 fps, the take at 120)
LABEL_STEP = 12
FPS = 120.0
TAKES = ("13_29", "13_30", "13_31")


@dataclass(frozen=True)
class Take:
    name: str
    angles: dict[str, np.ndarray]  # bone -> frames x channels (degrees), in channels.txt's order
    channels: dict[str, tuple[str, ...]]  # bone -> its channel names
    labels: np.ndarray  # per frame: 0-based exercise, from the 10 fps labels
    fps: float = FPS

    def features(self, representation: str = "quaternion") -> np.ndarray:
        """Every bone's rotation as features (:func:`core.features.stack`), the root's translation left out."""
        bones = []
        for bone, names in self.channels.items():
            xyz = np.zeros((len(self.labels), 3))
            for i, name in enumerate(names):
                if name.startswith("r"):
                    xyz[:, "xyz".index(name[1])] = np.radians(self.angles[bone][:, i])
            bones.append((xyz, "XYZ"))
        return features.stack(bones, representation)


    def columns(self) -> list[tuple[str, str]]:
        """Each feature column's bone and channel, as :meth:`features` lays them out (quaternions)."""
        return [(bone, c) for bone in self.channels for c in "wxyz"]

    def mirror(self) -> tuple[np.ndarray, np.ndarray] | None:
        """The feature columns' mirror left for right (:func:`core.mirror.of_columns`): CMU's ASF names a
        bone's sides ``l...`` and ``r...``."""
        return mirror.of_columns(self.columns())


def channels(path: Path = DATA / "channels.txt") -> dict[str, tuple[str, ...]]:
    """Each bone's channel names, in the AMC's order."""
    out = {}
    for line in path.read_text().splitlines():
        if line.strip():
            bone, *names = line.split()
            out[bone] = tuple(names)
    return out


def read(name: str, data: Path = DATA) -> Take:
    """One take: its angles and, per frame, the exercise being done."""
    names = channels(data / "channels.txt")
    rows: dict[str, list[list[float]]] = {bone: [] for bone in names}
    for line in (data / f"{name}.amc").read_text().splitlines():
        parts = line.split()
        if len(parts) > 1 and parts[0] in rows:
            rows[parts[0]].append([float(v) for v in parts[1:]])
    angles = {bone: np.array(v, dtype=float).reshape(-1, len(names[bone])) for bone, v in rows.items()}
    frames = min(len(a) for a in angles.values())
    labels = np.array((data / f"{name}_labels.txt").read_text().split(), dtype=np.int64) - 1
    per_frame = np.repeat(labels, LABEL_STEP)
    if len(per_frame) < frames:
        per_frame = np.concatenate([per_frame, np.full(frames - len(per_frame), per_frame[-1])])
    return Take(name, {b: a[:frames] for b, a in angles.items()}, names, per_frame[:frames])


def at_tempo(take: Take, up: int, down: int) -> Take:
    """``take`` done ``down / up`` times as fast: its angles (unwrapped) resampled by ``up / down``, the frame
    rate and each frame's label kept, as another person might do the same exercises more slowly or quickly."""
    angles = {b: signal.resample_poly(np.unwrap(a, period=360.0, axis=0), up, down, axis=0, padtype="line")
              for b, a in take.angles.items()}  # fmt: skip
    n = min(len(a) for a in angles.values())
    labels = take.labels[np.minimum(np.round(np.arange(n) * down / up).astype(int), len(take.labels) - 1)]
    return Take(take.name, {b: a[:n] for b, a in angles.items()}, take.channels, labels, take.fps)


def load(data: Path = DATA) -> list[Take]:
    """The three exercise takes."""
    return [read(name, data) for name in TAKES]
