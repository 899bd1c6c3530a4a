"""Periods (core/periods.py) against people's exercise bouts, and what they call a bout where people did one task.

    .venvs/dev/bin/python bench/periods.py      # prints the tables (part of make bench)

In sample: the exercise bouts of ``cmu_exercises`` (bench/data/cmu_exercises),
which chose :data:`core.periods.RETURN`.  Per
labelled bout: how far its poses lie from their own mirrors, and how near it
comes back, with the mirror and without.

Out of sample: the pick-and-place activities (bench/data/vmci_pick_and_place),
one person doing one task once a recording (subject 2 does it in two like
halves: pick and place on the table, then on the shelf), and the bundled
walks and jumps (bench/repetitions.py, ``gait_table``), which chose nothing.
"""

from __future__ import annotations

import itertools

import labels
import numpy as np
import repetitions

from mocapseg import core
from mocapseg.core import periods
from mocapseg.dev import amc


def _itself(Y: np.ndarray, M: np.ndarray, fps: float) -> float:
    """How far a stretch's poses lie from their own mirrors, as :func:`core.periods.period` reads it."""
    step = max(1, round(fps / periods.RATE_HZ))
    return float(periods._unlike(Y[::step], M[::step], 0)[0])


def _exercise_bouts() -> list[tuple[str, str, float, float, periods.Period | None, periods.Period | None]]:
    """Per labelled bout: its take, exercise, seconds, distance from its mirror, and its period with the mirror
    and without (:func:`core.periods.nearest_return`: how near each comes back, however far)."""
    out = []
    for take in amc.load():
        seg = core.segment(take.features(), take.fps, heading=repetitions.ROOT, mirror=take.mirror())
        Y, M = seg.kinds_space, seg.mirrored_space
        cuts = [0, *(np.flatnonzero(np.diff(take.labels)) + 1).tolist(), len(take.labels)]
        for a, b in itertools.pairwise(cuts):
            out.append((take.name, amc.EXERCISES[take.labels[a]], (b - a) / take.fps,
                        _itself(Y[a:b], M[a:b], take.fps), periods.nearest_return(Y[a:b], take.fps, M[a:b]),
                        periods.nearest_return(Y[a:b], take.fps)))  # fmt: skip
    return out


def _pick_and_place() -> list[tuple[str, float, periods.Period | None]]:
    """Per activity of each pick-and-place recording longer than a second: its recording, seconds and period."""
    out = []
    for rec in labels.load():
        seg = core.segment(labels.rotation_features(rec.markers), labels.FPS)
        for a, b in seg.at(level="activity").segments:
            if b - a > labels.FPS:
                out.append((rec.name, (b - a) / labels.FPS, periods.nearest_return(seg.trajectory[a:b], labels.FPS)))
    return out


def _cell(p: periods.Period | None, fps: float) -> str:
    return "none" if p is None else f"{p.unlike:.2f} at {p.rows / fps:.1f} s{' (sides)' if p.mirrored else ''}"


def in_bouts(seg: core.Segmentation) -> np.ndarray:
    """Per frame of a repetition-level segmentation: whether it lies inside a bout of repetitions."""
    inside = np.zeros(seg.frames, dtype=bool)
    for (a, b), bout in zip(seg.segments, seg.bouts.tolist(), strict=True):
        inside[a:b] |= bout >= 0
    return inside


def coverage(mirrored: bool = True) -> tuple[float, dict[str, float]]:
    """The share of the exercise takes' frames inside bouts of repetitions, in all and per exercise."""
    inside_all, total, per = 0, 0, {}
    for take in amc.load():
        seg = core.segment(take.features(), take.fps, heading=repetitions.ROOT,
                           mirror=take.mirror() if mirrored else None).at(level="repetition")  # fmt: skip
        inside = in_bouts(seg)
        inside_all, total = inside_all + int(inside.sum()), total + len(inside)
        for label in np.unique(take.labels).tolist():
            per.setdefault(amc.EXERCISES[label], []).append(inside[take.labels == label])
    return inside_all / total, {k: float(np.concatenate(v).mean()) for k, v in per.items()}


def picked_share() -> float:
    """The share of the pick-and-place recordings' frames the repetition level puts inside bouts."""
    inside = total = 0
    for rec in labels.load():
        seg = core.segment(labels.rotation_features(rec.markers), labels.FPS, level="repetition")
        inside += sum(b - a for (a, b), bout in zip(seg.segments, seg.bouts.tolist(), strict=True) if bout >= 0)
        total += rec.frames
    return inside / total


def bouts_table() -> str:
    rows = ["| take | exercise | seconds | from its own mirror | comes back (mirror read) | without the mirror |",
            "|---|---|---:|---:|---|---|"]  # fmt: skip
    for name, exercise, seconds, itself, mirrored, plain in _exercise_bouts():
        rows.append(f"| {name} | {exercise} | {seconds:.1f} | {itself:.2f} | {_cell(mirrored, amc.FPS)} | "
                    f"{_cell(plain, amc.FPS)} |")  # fmt: skip
    return "\n".join(rows)


def pick_and_place_table() -> str:
    rows = ["| recording | activity (s) | comes back |", "|---|---:|---|"]
    for name, seconds, p in _pick_and_place():
        rows.append(f"| {name} | {seconds:.1f} | {_cell(p, labels.FPS)} |")
    return "\n".join(rows)


def return_table(values: tuple[float, ...] = (0.6, 0.7, 0.8, 0.85, 0.9, 1.0)) -> str:
    """Per value of RETURN: exercise coverage (in sample), the pick-and-place frames in bouts and the bundled
    walks' and jumps' phase-free F1 (out of sample)."""
    rows = ["| RETURN | exercises: frames in bouts | pick-and-place: frames in bouts | walks, jumps: phase-free F1 |",
            "|---:|---:|---:|---|"]  # fmt: skip
    shipped_value = periods.RETURN
    for value in values:
        with repetitions.constants(periods, RETURN=value):
            covered, _ = coverage()
            f1 = [f"{name} {score:.3f}" for name, score in repetitions.gait_scores()]
            shipped = " (shipped)" if value == shipped_value else ""
            rows.append(f"| {value}{shipped} | {covered:.3f} | {picked_share():.3f} | {', '.join(f1)} |")
    return "\n".join(rows)


def coverage_table() -> str:
    with_mirror, per = coverage()
    without, per_plain = coverage(mirrored=False)
    rows = ["| exercise | frames in bouts, mirror read | without the mirror |", "|---|---:|---:|"]
    rows += [f"| {k} | {v:.3f} | {per_plain[k]:.3f} |" for k, v in per.items()]
    rows.append(f"| all | **{with_mirror:.3f}** | {without:.3f} |")
    return "\n".join(rows)


if __name__ == "__main__":
    print(bouts_table(), pick_and_place_table(), coverage_table(), return_table(), sep="\n\n")
