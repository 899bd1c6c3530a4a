"""Activities against people's labels: which exercise is done when, in three warm-ups of one person (cmu_exercises).

    .venvs/dev/bin/python bench/activities.py      # prints the tables (part of make bench)

Boundaries are the label changes, scored one-to-one within 1 s (the labels
are at 10 fps and the transitions short).  Kinds are scored over the three
takes at once: the normalised Hamming distance between the frame labels and
the found ones after matching each found kind to one exercise so that most
frames agree (``scipy.optimize.linear_sum_assignment``), and the adjusted
Rand index beside it.

Beside :mod:`core.activities` (its constants chosen on these takes):

- the peer: ruptures' ``KernelCPD`` (rbf kernel, its own width) on the
  windows of every filtered column (ours reads them on the take's principal
  components), its penalty the best on these takes, and Ward clustering of its
  segments' mean windows *given* the true number of exercises;
- k-means on the windows given that number;
- chance: each take's found boundaries shifted round the take by a random
  offset (200 draws), and for kinds every frame given a random one of the
  true number of kinds in runs as long as the found activities.

Out of sample, the pick-and-place recordings (bench/data/vmci_pick_and_place):
each is one person doing one task once, so a tool that reads activities
gives each recording few and the fifteen one kind.
"""

from __future__ import annotations

import itertools

import labels
import numpy as np
import repetitions
from scipy.cluster.hierarchy import fcluster, linkage
from scipy.optimize import linear_sum_assignment

from mocapseg import core
from mocapseg.core import activities
from mocapseg.core.lowpass import lowpass
from mocapseg.dev import amc, evaluate

TOLERANCE_S = 1.0
CHANCE_DRAWS = 200


def hamming(true: np.ndarray, found: np.ndarray) -> float:
    """Normalised Hamming distance after matching each found label to one true label (most frames agreeing)."""
    t, f = np.unique(true), np.unique(found)
    agree = np.array([[np.sum((found == b) & (true == a)) for a in t] for b in f])
    rows, cols = linear_sum_assignment(-agree)
    return 1.0 - agree[rows, cols].sum() / len(true)


def f1(found: list[np.ndarray], truth: list[np.ndarray], fps: float) -> float:
    m = [evaluate.match(f, t, TOLERANCE_S * fps) for f, t in zip(found, truth, strict=True)]
    matched, predicted, reference = (sum(getattr(x, k) for x in m) for k in ("matched", "predicted", "reference"))
    return 2 * matched / (predicted + reference) if predicted + reference else 1.0


def _takes() -> list[tuple[amc.Take, np.ndarray, np.ndarray]]:
    """Each take, its features and the label changes (rows)."""
    return [(take, take.features(), np.flatnonzero(np.diff(take.labels)) + 1) for take in amc.load()]


def _windows(takes) -> list[np.ndarray]:
    """Each take's windows of every filtered column, as the peer and k-means read them."""
    return [activities.windows(lowpass(X, take.fps, 3.0, 5), take.fps) for take, X, _ in takes]


def _ours(takes, penalty: float = activities.PENALTY) -> list[core.Segmentation]:
    with repetitions.constants(activities, PENALTY=penalty):
        return [core.segment(X, t.fps, level="activity") for t, X, _ in takes]


def _spans(seg: core.Segmentation) -> np.ndarray:
    return np.diff([0, *seg.boundaries.tolist(), seg.frames])


def _kinds_of(takes, segs: list[core.Segmentation]) -> tuple[np.ndarray, int]:
    """Frame labels over the takes from the activity kinds across them, and how many kinds."""
    found = core.grouping.activity_kinds(segs)
    frames = np.concatenate([np.repeat(k, _spans(s)) for k, s in zip(found, segs, strict=True)])
    return frames, len(np.unique(frames))


def _peer(takes, windows: list[np.ndarray], penalty: float) -> tuple[list[np.ndarray], np.ndarray]:
    """ruptures' KernelCPD on the windows, and Ward clustering of its segments given the true number of kinds."""
    import ruptures

    cuts, means, spans = [], [], []
    for (take, X, _), W in zip(takes, windows, strict=True):
        step = activities.step(take.fps)
        found = ruptures.KernelCPD(kernel="rbf", min_size=10).fit(W).predict(pen=penalty)
        edges = [0, *found]
        cuts.append(np.array(found[:-1]) * step)
        means += [W[a:b].mean(axis=0) for a, b in itertools.pairwise(edges)]
        spans.append(np.diff([0, *(np.array(found[:-1]) * step).tolist(), len(X)]))
    k = len(np.unique(np.concatenate([t.labels for t, _, _ in takes])))
    labels_ = fcluster(linkage(np.array(means), "ward"), k, "maxclust")
    frames = np.repeat(labels_, np.concatenate(spans))
    return cuts, frames


def _kmeans_windows(takes, W: list[np.ndarray]) -> np.ndarray:
    step = activities.step(takes[0][0].fps)
    k = len(np.unique(np.concatenate([t.labels for t, _, _ in takes])))
    found = repetitions._kmeans(np.vstack(W), k)
    return np.concatenate([np.repeat(f, step)[: len(X)] for f, (_, X, _) in
                           zip(np.split(found, np.cumsum([len(w) for w in W])[:-1]), takes, strict=True)])  # fmt: skip


def _chance(takes, segs) -> tuple[float, float]:
    rng = np.random.default_rng(0)
    truth = [c for _, _, c in takes]
    f = []
    for _ in range(CHANCE_DRAWS):
        shifted = [np.sort((s.boundaries + rng.integers(s.frames)) % s.frames) for s in segs]
        f.append(f1(shifted, truth, takes[0][0].fps))
    k = len(np.unique(np.concatenate([t.labels for t, _, _ in takes])))
    true = np.concatenate([t.labels for t, _, _ in takes])
    h = [hamming(true, np.concatenate([np.repeat(rng.integers(k, size=len(_spans(s))), _spans(s)) for s in segs]))
         for _ in range(CHANCE_DRAWS)]  # fmt: skip
    return float(np.mean(f)), float(np.mean(h))


def _picked(takes, grid: tuple[float, ...]) -> list[tuple[str, float, float]]:
    """Leave one take out: the penalty best on the other two, and the left-out take's F1 with it."""
    fps = takes[0][0].fps
    scores = {p: [f1([s.boundaries], [c], fps) for s, (_, _, c) in zip(_ours(takes, p), takes, strict=True)]
              for p in grid}  # fmt: skip
    out = []
    for i, (take, _, _) in enumerate(takes):
        others = [j for j in range(len(takes)) if j != i]
        best = max(grid, key=lambda p: (np.mean([scores[p][j] for j in others]), -abs(p - activities.PENALTY)))
        out.append((take.name, best, scores[best][i]))
    return out


def exercises_table() -> str:
    """Ours, the peer, k-means and chance on cmu_exercises."""
    takes = _takes()
    fps = takes[0][0].fps
    true = np.concatenate([t.labels for t, _, _ in takes])
    truth = [c for _, _, c in takes]
    segs = _ours(takes)
    frames, found_k = _kinds_of(takes, segs)
    adjusted_rand = repetitions.adjusted_rand
    windows = _windows(takes)
    peer_grid = (2.0, 5.0, 10.0, 20.0, 40.0)
    peer = {p: _peer(takes, windows, p) for p in peer_grid}
    best_peer = max(peer_grid, key=lambda p: f1(peer[p][0], truth, fps))
    peer_cuts, peer_frames = peer[best_peer]
    km = _kmeans_windows(takes, windows)
    chance_f1, chance_h = _chance(takes, segs)
    k = len(np.unique(true))
    rows = [
        "| method | bout boundaries F1 at 1 s | kinds | Hamming | ARI |",
        "|---|---:|---:|---:|---:|",
        f"| core.activities (in sample) | {f1([s.boundaries for s in segs], truth, fps):.3f} | {found_k} found | "
        f"{hamming(true, frames):.3f} | {adjusted_rand(list(true), list(frames)):.3f} |",
        f"| ruptures KernelCPD (penalty {best_peer:g}, best here) + Ward | {f1(peer_cuts, truth, fps):.3f} | "
        f"{k} given | {hamming(true, peer_frames):.3f} | {adjusted_rand(list(true), list(peer_frames)):.3f} |",
        f"| k-means on the windows | | {k} given | {hamming(true, km):.3f} | "
        f"{adjusted_rand(list(true), list(km)):.3f} |",
        f"| chance | {chance_f1:.3f} | {k} | {chance_h:.3f} | 0 |",
    ]
    rows += ["", "Leave one take out (the penalty chosen on the other two; grid 6-14):", "",
             "| take left out | penalty chosen | its F1 | with the shipped penalty |",
             "|---|---:|---:|---:|"]  # fmt: skip
    shipped = {t.name: f1([s.boundaries], [c], fps) for s, (t, _, c) in zip(segs, takes, strict=True)}
    for name, p, score in _picked(takes, (6.0, 8.0, 10.0, 12.0, 14.0)):
        rows.append(f"| {name} | {p:g} | {score:.3f} | {shipped[name]:.3f} |")
    return "\n".join(rows)


def penalty_table(values: tuple[float, ...] = (5.0, 6.0, 8.0, 9.0, 10.0, 11.0, 12.0, 14.0, 20.0)) -> str:
    """Bout boundaries F1 on cmu_exercises, and activities per pick-and-place recording, at each penalty."""
    takes = _takes()
    fps = takes[0][0].fps
    truth = [c for _, _, c in takes]
    recs = labels.load()
    feats = [labels.rotation_features(r.markers) for r in recs]
    rows = ["| penalty | exercises F1 at 1 s | pick-and-place: activities per recording (median, max) |",
            "|---:|---:|---|"]  # fmt: skip
    for p in values:
        segs = _ours(takes, p)
        with repetitions.constants(activities, PENALTY=p):
            counts = [len(core.segment(X, labels.FPS, level="activity").kinds) for X in feats]
        mark = " (shipped)" if p == activities.PENALTY else ""
        rows.append(f"| {p:g}{mark} | {f1([s.boundaries for s in segs], truth, fps):.3f} | "
                    f"{np.median(counts):g}, {max(counts)} |")  # fmt: skip
    return "\n".join(rows)


def tolerance_table(values: tuple[float, ...] = (0.1, 0.14, 0.17, 0.18, 0.2, 0.23, 0.26, 0.3)) -> str:
    """Kinds across the exercise takes, and across the fifteen pick-and-place recordings, at each tolerance."""
    adjusted_rand = repetitions.adjusted_rand
    takes = _takes()
    true = np.concatenate([t.labels for t, _, _ in takes])
    segs = _ours(takes)
    recs = labels.load()
    pick = [core.segment(labels.rotation_features(r.markers), labels.FPS, level="activity") for r in recs]
    rows = ["| tolerance | exercises: kinds (7 true) | Hamming | ARI | pick-and-place: kinds over 15 recordings |",
            "|---:|---:|---:|---:|---:|"]  # fmt: skip
    for tol in values:
        with repetitions.constants(activities, KIND_TOLERANCE=tol):
            frames, k = _kinds_of(takes, segs)
            pk = len(np.unique(np.concatenate(core.grouping.activity_kinds(pick))))
        mark = " (shipped)" if tol == activities.KIND_TOLERANCE else ""
        rows.append(f"| {tol:g}{mark} | {k} | {hamming(true, frames):.3f} | "
                    f"{adjusted_rand(list(true), list(frames)):.3f} | {pk} |")  # fmt: skip
    return "\n".join(rows)


if __name__ == "__main__":
    print("## Activities: cmu_exercises\n")
    print(exercises_table())
    print("\n### Penalty\n")
    print(penalty_table())
    print("\n### Kind tolerance\n")
    print(tolerance_table())
