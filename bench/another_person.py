"""The exercise takes as another person might do them: slower, faster, left for right, facing elsewhere.

    .venvs/dev/bin/python bench/another_person.py      # prints the table (part of make bench)

``cmu_exercises`` holds one person, and it chose the constants of the
activity and repetition levels (core/activities.py, core/periods.py).
Another person doing the same warm-up does it at another tempo, may lead
with the other side, and faces another way in another lab.  Each row
changes all three takes one such way, labels alongside, and scores what
the table in bench/activities.py and bench/periods.py score: the share of
frames inside bouts of repetitions, bout boundaries at 1 s, and the kinds
across the three takes (normalised Hamming, ARI), with the number of kinds
found, beside the peer of bench/activities.py (ruptures' KernelCPD at the penalty best on the takes as
recorded).  No constant was chosen on these rows.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import activities as bench_activities
import numpy as np
import periods
import repetitions
from scipy.spatial.transform import Rotation

from mocapseg import core
from mocapseg.core import activities, features, mirror
from mocapseg.core.lowpass import lowpass
from mocapseg.dev import amc


@dataclass(frozen=True)
class Version:
    """One take changed: its features, frame rate, labels per frame, and its columns' mirror."""

    name: str
    features: np.ndarray
    fps: float
    labels: np.ndarray
    mirror: tuple[np.ndarray, np.ndarray] | None


def _as_recorded(take: amc.Take) -> Version:
    return Version(take.name, take.features(), take.fps, take.labels, take.mirror())


def _tempo(up: int, down: int) -> Callable[[amc.Take], Version]:
    """The take done ``down / up`` times as fast (:func:`mocapseg.dev.amc.at_tempo`)."""
    return lambda take: _as_recorded(amc.at_tempo(take, up, down))


def _half_rate(take: amc.Take) -> Version:
    """Every other frame: the same motion at 60 fps."""
    v = _as_recorded(take)
    return Version(v.name, v.features[::2], v.fps / 2, v.labels[::2], v.mirror)


def _mirrored(take: amc.Take) -> Version:
    """Left for right: every column replaced by its mirror (:func:`core.mirror.apply`)."""
    v = _as_recorded(take)
    assert v.mirror is not None
    return Version(v.name, mirror.apply(v.features, v.mirror), v.fps, v.labels, v.mirror)


def _turned(degrees: float) -> Callable[[amc.Take], Version]:
    """The body facing ``degrees`` further about the vertical (ASF's y axis) all through the take."""

    def change(take: amc.Take) -> Version:
        v = _as_recorded(take)
        X = v.features.copy()
        root = X[:, 0:4]  # w x y z, the root's rotation (repetitions.ROOT)
        turned = Rotation.from_euler("y", degrees, degrees=True) * Rotation.from_quat(root[:, [1, 2, 3, 0]])
        X[:, 0:4] = features.continuous_quaternions(turned.as_quat()[:, [3, 0, 1, 2]])  # the signs a take gets
        return Version(v.name, X, v.fps, v.labels, v.mirror)

    return change


CHANGES: dict[str, Callable[[amc.Take], Version]] = {
    "as recorded (in sample)": _as_recorded,
    "a fifth slower (0.8 x the tempo)": _tempo(5, 4),
    "a quarter faster (1.25 x the tempo)": _tempo(4, 5),
    "left for right": _mirrored,
    "facing 90 degrees away": _turned(90.0),
    "60 fps": _half_rate,
}


#: the peer's penalty: the best on the takes as recorded (bench/activities.py, ``exercises_table``)
PEER_PENALTY = 10.0


def _peer_cuts(versions: list[Version]) -> list[np.ndarray]:
    """ruptures' KernelCPD (bench/activities.py's peer) on the versions: its bout boundaries (rows)."""
    takes = [(v, v.features, None) for v in versions]
    windows = [activities.windows(lowpass(v.features, v.fps, 3.0, 5), v.fps) for v in versions]
    return bench_activities._peer(takes, windows, PEER_PENALTY)[0]


def scores(versions: list[Version]) -> dict[str, float]:
    """Frames in bouts, bout boundaries F1 at 1 s (ours and the peer's), kinds found, Hamming and ARI over the
    versions."""
    inside = total = 0
    segs = []
    for v in versions:
        seg = core.segment(v.features, v.fps, heading=repetitions.ROOT, mirror=v.mirror)
        rows = periods.in_bouts(seg.at(level="repetition"))
        inside, total = inside + int(rows.sum()), total + len(rows)
        segs.append(seg.at(level="activity"))
    fps = versions[0].fps
    truth = [np.flatnonzero(np.diff(v.labels)) + 1 for v in versions]
    frames, kinds = bench_activities._kinds_of(versions, segs)
    true = np.concatenate([v.labels for v in versions])
    return {"coverage": inside / total, "f1": bench_activities.f1([s.boundaries for s in segs], truth, fps),
            "peer": bench_activities.f1(_peer_cuts(versions), truth, fps), "kinds": kinds,
            "hamming": bench_activities.hamming(true, frames),
            "ari": repetitions.adjusted_rand(list(true), list(frames))}  # fmt: skip


def table() -> str:
    takes = amc.load()
    true_kinds = len(np.unique(np.concatenate([t.labels for t in takes])))
    rows = ["| the takes, changed | frames in bouts | bout boundaries F1 at 1 s | the peer's (KernelCPD) | kinds "
            f"(true: {true_kinds}) | Hamming | ARI |", "|---|---:|---:|---:|---:|---:|---:|"]  # fmt: skip
    for label, change in CHANGES.items():
        s = scores([change(t) for t in takes])
        rows.append(f"| {label} | {s['coverage']:.3f} | {s['f1']:.3f} | {s['peer']:.3f} | {s['kinds']} | "
                    f"{s['hamming']:.3f} | "
                    f"{s['ari']:.3f} |")  # fmt: skip
    return "\n".join(rows)


if __name__ == "__main__":
    print(table())
