"""Every method against human primitive labels: pick-and-place recordings of two people (bench/data).

    .venvs/dev/bin/python bench/labels.py          # prints the tables (part of make bench)

The recordings are optical markers, not joint angles, so two feature sets
are built from them (``rotation_features``, ``position_features``).  The
reference boundaries are the starts and ends of the labelled segments
(``_part`` sub-movements left out), counted from the first labelled frame,
without those within the tolerance of either end.  Scores pool the matches
of all recordings (one-to-one, at 10 and 20 frames: 1/6 s and 1/3 s at 60 Hz).

Chance: each method's own boundaries, circularly shifted by a random offset
within their recording (200 draws), scored the same way: what a method with
the same number and spacing of cuts, placed without looking, would score.

People differ more than recordings do, so the first view is per person:
each method at its defaults, and with the settings a user can turn
(``merge_angle`` and ``min_length``, and the baselines' own constant) chosen
on the other person and scored on this one (leave one person out), with
each person's F1, chance and the worse of the two.  The second view leaves
one recording out: the value is chosen on the other recordings of both
people and scored on the one left out, for each in turn; the table reports
the pooled held-out scores.
"""

from __future__ import annotations

import itertools
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from mocapseg import core
from mocapseg.core import baselines, features
from mocapseg.dev import evaluate

DATA = Path(__file__).resolve().parent / "data" / "vmci_pick_and_place"
TOLERANCES = (10, 20)
FPS = 60.0
CHANCE_DRAWS = 200


@dataclass(frozen=True)
class Recording:
    name: str
    markers: dict[str, np.ndarray]  # name -> frames x 3 (metres), occlusions interpolated
    edges: np.ndarray  # every labelled start and end, as rows of the cropped take
    frames: int
    labelled: tuple[tuple[int, int, str], ...] = ()  # (start, end, label) of every labelled segment, as rows

    def reference(self, tolerance: int) -> np.ndarray:
        """The boundaries to find: the labelled edges, without those within ``tolerance`` of either end."""
        return self.edges[(self.edges > tolerance) & (self.edges < self.frames - 1 - tolerance)]


def person(name: str) -> str:
    """The person a recording is of: ``subject1_run3`` -> ``subject1``."""
    return name.split("_run")[0]


def people(recordings: list[Recording]) -> dict[str, list[int]]:
    """Each person's recordings, as indices into ``recordings``."""
    out: dict[str, list[int]] = {}
    for i, r in enumerate(recordings):
        out.setdefault(person(r.name), []).append(i)
    return out


def _read_tsv(path: Path) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    lines = path.read_text().splitlines()
    names = next(line for line in lines if line.startswith("MARKER_NAMES")).split("\t")[1:]
    start = next(i for i, line in enumerate(lines) if line.startswith("Frame\t")) + 1
    rows = [line.split("\t") for line in lines[start:] if line.strip()]
    table = np.array([[np.nan if v == "null" else float(v) for v in row[: 2 + 3 * len(names)]] for row in rows])
    frame = table[:, 0].astype(int)
    markers = {}
    for i, name in enumerate(names):
        xyz = table[:, 2 + 3 * i : 5 + 3 * i] / 1000.0
        good = np.isfinite(xyz).all(axis=1)
        if good.sum() < 2:
            continue
        t = np.arange(len(xyz))
        markers[name] = np.column_stack([np.interp(t, t[good], xyz[good, j]) for j in range(3)])
    return frame, markers


def load() -> list[Recording]:
    """Every recording, cropped to its labelled frames, with its labelled edges."""
    out = []
    for tsv in sorted(DATA.glob("*.tsv")):
        frame, markers = _read_tsv(tsv)
        segments = json.loads(tsv.with_name(f"{tsv.stem}_manually_segmented.json").read_text())
        whole = [s for s in segments if not s["label"].endswith("_part")]
        first = min(s["start index"] for s in whole)
        last = max(s["end index"] for s in whole)
        rows = np.flatnonzero((frame >= first) & (frame <= last))
        edges = np.unique([s[k] for s in whole for k in ("start index", "end index")]) - first
        labelled = tuple((s["start index"] - first, s["end index"] - first, s["label"]) for s in whole)
        out.append(Recording(tsv.stem, {k: v[rows] for k, v in markers.items()}, edges, len(rows), labelled))
    return out


def _frame(origin: np.ndarray, right: np.ndarray, left: np.ndarray) -> np.ndarray:
    """An orthonormal frame (frames x 3 x 3, columns x y z) from three markers of one rigid body."""
    x = right - left
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    up = origin - (right + left) / 2
    z = np.cross(x, up)
    z /= np.linalg.norm(z, axis=1, keepdims=True)
    return np.stack([x, np.cross(z, x), z], axis=2)


def rotation_features(m: dict[str, np.ndarray]) -> np.ndarray:
    """The back's orientation, the hand's relative to the back (quaternions), and the upper-arm and forearm
    directions in the back's frame: the rotation-like features the paper's joint angles stand for."""
    back = _frame(m["Back top"], m["Back right"], m["Back left"])
    hand = _frame(m["Hand top"], m["Hand right"], m["Hand left"])
    relative = np.einsum("nji,njk->nik", back, hand)

    def quaternions(R: np.ndarray) -> np.ndarray:
        xyzw = Rotation.from_matrix(R).as_quat()
        return features.continuous_quaternions(xyzw[:, [3, 0, 1, 2]])

    def direction(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        v = (b - a) / np.linalg.norm(b - a, axis=1, keepdims=True)
        return np.einsum("nji,nj->ni", back, v)

    upper = direction(m["Shoulder"], m["Elbow"])
    fore = direction(m["Elbow"], m["Hand top"])
    return np.hstack([quaternions(back), quaternions(relative), upper, fore])


def position_features(m: dict[str, np.ndarray]) -> np.ndarray:
    """The arm markers' positions (metres)."""
    return np.hstack([m[k] for k in ("Shoulder", "Elbow", "Hand top", "Hand right", "Hand left")])


FEATURES = {"rotation-like": rotation_features, "positions": position_features}


# --- scoring -------------------------------------------------------------------------------------------


def pooled(predictions: list[np.ndarray], recordings: list[Recording], tolerance: int) -> tuple[float, ...]:
    """Precision, recall, F1 from the matches of every recording together, and boundaries per second."""
    tp = npred = nref = 0
    for p, r in zip(predictions, recordings):
        m = evaluate.match(p, r.reference(tolerance), tolerance)
        tp, npred, nref = tp + m.matched, npred + m.predicted, nref + m.reference
    precision = tp / npred if npred else 0.0
    recall = tp / nref if nref else 0.0
    f1 = 2 * precision * recall / (precision + recall) if precision + recall else 0.0
    seconds = sum(r.frames for r in recordings) / FPS
    return precision, recall, f1, npred / seconds


def chance(predictions: list[np.ndarray], recordings: list[Recording], tolerance: int, seed: int = 0) -> float:
    """Mean pooled F1 of the same boundaries circularly shifted by a random offset within each recording."""
    rng = np.random.default_rng(seed)
    scores = []
    for _ in range(CHANCE_DRAWS):
        shifted = [np.sort((p + rng.integers(0, r.frames)) % r.frames) for p, r in zip(predictions, recordings)]
        scores.append(pooled(shifted, recordings, tolerance)[2])
    return float(np.mean(scores))


# --- methods and the settings a user can turn -------------------------------------------------------------

ANGLES = (30.0, 45.0, 60.0, 75.0, 90.0, 105.0, 120.0, 135.0, 150.0)
LENGTHS = (0.0, 0.1, 0.2, 0.3, 0.5)
SPEED_FRACTIONS = (0.1, 0.2, 0.3, 0.4, 0.5)
CURVATURE_FACTORS = (2.0, 3.0, 4.0, 6.0, 8.0)


def grid(method: str) -> list[dict[str, float]]:
    if method in ("hcc", "hcc+"):
        return [{"merge_angle": a, "min_length": s} for a, s in itertools.product(ANGLES, LENGTHS)]
    if method == "velocity":
        return [{"fraction": f, "min_length": s} for f, s in itertools.product(SPEED_FRACTIONS, LENGTHS)]
    return [{"factor": f, "min_length": s} for f, s in itertools.product(CURVATURE_FACTORS, LENGTHS)]


def cut(seg: core.Segmentation, choice: dict[str, float]) -> np.ndarray:
    """The boundaries of ``seg`` at one grid point, without filtering or PCA again."""
    if "merge_angle" in choice:
        return seg.at(**choice).boundaries
    Z = seg.trajectory
    if "fraction" in choice:
        rows = baselines.velocity_boundaries(Z, choice["fraction"])
    else:
        rows = baselines.curvature_boundaries(Z, FPS, choice["factor"])
    keep = core.pipeline.shortest_first(rows, core.pipeline.turns(Z, rows), len(Z), choice["min_length"] * FPS)
    return rows[keep]


def _choose(cuts: list[list[np.ndarray]], recordings: list[Recording], train: list[int], tolerance: int) -> int:
    """The grid point with the best pooled F1 on the ``train`` recordings."""
    chosen = [recordings[j] for j in train]
    return int(np.argmax([pooled([cuts[j][g] for j in train], chosen, tolerance)[2] for g in range(len(cuts[0]))]))


def cross_validated(segs: list[core.Segmentation], recordings: list[Recording], method: str, tolerance: int,
                    groups: list[list[int]]):  # fmt: skip
    """Leave one group of recordings out: the grid point best on the others, scored on the group left out.

    Returns each recording's held-out boundaries and the point chosen for it."""
    points = grid(method)
    cuts = [[cut(s, c) for c in points] for s in segs]  # recording x grid point
    held_out: list[np.ndarray] = [np.empty(0)] * len(recordings)
    chosen: list[dict[str, float]] = [{}] * len(recordings)
    for group in groups:
        best = _choose(cuts, recordings, [j for j in range(len(recordings)) if j not in group], tolerance)
        for i in group:
            held_out[i], chosen[i] = cuts[i][best], points[best]
    return held_out, chosen


def _settings(chosen: list[dict[str, float]]) -> str:
    return "; ".join(sorted({", ".join(f"{k} {v:g}" for k, v in c.items()) for c in chosen}))


def per_person(segs, recordings, method: str, tolerance: int) -> list[str]:
    """Two rows: the method at its defaults, and with its settings chosen on the other person."""
    groups = people(recordings)
    held, chosen = cross_validated(segs, recordings, method, tolerance, list(groups.values()))
    rows = []
    picked = "; ".join(f"for {p}: {_settings([chosen[members[0]]])}" for p, members in groups.items())
    for label, predictions, settings in (("defaults", [s.boundaries for s in segs], ""),
                                         ("chosen on the other person", held, f" ({picked})")):  # fmt: skip
        cells, scores = [], []
        for rows_of in groups.values():
            p = [predictions[i] for i in rows_of]
            r = [recordings[i] for i in rows_of]
            f = pooled(p, r, tolerance)[2]
            scores.append(f)
            cells.append(f"{f:.3f} | {chance(p, r, tolerance):.3f}")
        rows.append(f"| {method} | {label}{settings} | {' | '.join(cells)} | **{min(scores):.3f}** |")
    return rows


def tables() -> str:
    recordings = load()
    groups = people(recordings)
    seconds = sum(r.frames for r in recordings) / FPS
    refs = [sum(len(r.reference(t)) for r in recordings) for t in TOLERANCES]
    counts = ", ".join(f"{n} at {t} frames ({n / seconds:.2f} per second)" for n, t in zip(refs, TOLERANCES))
    who = ", ".join(f"{p} ({len(rows)} recordings)" for p, rows in groups.items())
    out = [
        f"{len(recordings)} recordings of {who}, {seconds:.0f} s; reference boundaries (those within the "
        f"tolerance of either end left out): {counts}. Pooled one-to-one matching; chance = the same cuts "
        f"circularly shifted (mean of {CHANCE_DRAWS} draws).",
    ]
    for feature_name, build in FEATURES.items():
        X = [build(r.markers) for r in recordings]
        segs = {method: [core.segment(x, FPS, method=method) for x in X] for method in core.METHODS}
        for tolerance in TOLERANCES:
            title = f"{feature_name} features, tolerance {tolerance} frames ({tolerance / FPS:.2f} s)"
            head = " | ".join(f"{p} F1 | {p} chance" for p in groups)
            rows = [f"| method | settings | {head} | worse person |",
                    "|---|---|" + "---:|" * (2 * len(groups) + 1)]  # fmt: skip
            for method in core.METHODS:
                rows += per_person(segs[method], recordings, method, tolerance)
            out.append(f"\n**{title}: per person**\n\n" + "\n".join(rows))
            rows = [
                "| method | settings | precision | recall | F1 | chance F1 | boundaries/s |",
                "|---|---|---:|---:|---:|---:|---:|",
            ]
            for method in core.METHODS:
                predictions = [s.boundaries for s in segs[method]]
                p, r, f, rate = pooled(predictions, recordings, tolerance)
                rows.append(f"| {method} | defaults | {p:.3f} | {r:.3f} | {f:.3f} | "
                            f"{chance(predictions, recordings, tolerance):.3f} | {rate:.2f} |")  # fmt: skip
                held, chosen = cross_validated(segs[method], recordings, method, tolerance,
                                               [[i] for i in range(len(recordings))])  # fmt: skip
                p, r, f, rate = pooled(held, recordings, tolerance)
                rows.append(f"| {method} | held-out recording ({_settings(chosen)}) | {p:.3f} | {r:.3f} | "
                            f"{f:.3f} | {chance(held, recordings, tolerance):.3f} | {rate:.2f} |")  # fmt: skip
            out.append(f"\n**{title}: leave one recording out**\n\n" + "\n".join(rows))
    return "\n".join(out)


if __name__ == "__main__":
    print(tables())
