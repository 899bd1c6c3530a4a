"""Kinds across takes: one set of kinds for the primitives of many takes (a library)."""

from __future__ import annotations

import dataclasses
from collections import Counter
from collections.abc import Hashable, Sequence

import numpy as np

from . import activities, kinds
from .checks import as_trajectory
from .pipeline import Segmentation

#: what grouping needs of a take: its detail's scatter (``Z.T @ Z``), the detail's components, its segments'
#: paths in the detail (:func:`core.kinds.paths`) and its mean pose (``Segmentation.centre``)
Part = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


def group(takes: Sequence[tuple[np.ndarray, Segmentation]], tolerance: float | None = None) -> list[np.ndarray]:
    """One array of kinds per take, for the segments of each ``(features, segmentation)``, consistent across
    all of them: the same reach in two takes gets the same kind.

    The takes' details (each filtered, as its segmentation made it, on nearly every component:
    :data:`core.pca.DETAIL_VARIANCE`) are put in one principal-component space fitted to all of them at the
    takes' variance share, each where its mean pose lies, so their paths are comparable; the takes must
    share their feature columns (one skeleton, one representation).  The number of kinds is chosen by the
    tolerance (:data:`core.kinds.LIBRARY_TOLERANCE`); the result does not depend on the order of the takes."""
    if not takes:
        return []
    for i, (X, seg) in enumerate(takes):
        X = as_trajectory(X, name=f"features of take {i}")
        if X.shape != (seg.frames, seg.basis.shape[1]):
            raise ValueError(
                f"take {i}: features of shape {X.shape} for a segmentation of {seg.frames} frames x "
                f"{seg.basis.shape[1]} columns: give each take's segmentation with the features it was made from"
            )
    return group_paths([part(seg) for _, seg in takes], takes[0][1].settings.variance, tolerance)


def part(seg: Segmentation) -> Part:
    """What :func:`group_paths` needs of a take, from its segmentation."""
    return seg.detail.T @ seg.detail, seg.basis, kinds.paths(seg.detail, seg.segments), seg.centre


def grouped(segmentations: Sequence[Segmentation], found: Sequence[np.ndarray], level: str) -> list[Segmentation]:
    """Each segmentation with its primitives' kinds from :func:`group`, at ``level``; at the repetition level
    one pattern of primitive kinds is one kind of segment in every take (numbered by how many segments of all
    the takes hold it, then by the pattern), so a repetition's kind says the same in each take of a library.
    A take's own patterns are numbered in the order they come instead.  Activities are given kinds across the
    takes too (:func:`activity_kinds`): the jumping jacks of two takes are one kind."""
    repeated = [s.with_kinds(k).at(level="repetition") for s, k in zip(segmentations, found, strict=True)]
    held = Counter(s.patterns[k] for s in repeated for k in s.kinds.tolist())
    table = tuple(sorted(held, key=lambda h: (-held[h], h)))
    acts = activity_kinds(segmentations)
    return [dataclasses.replace(s, grouped_activities=a).with_kinds(k, table).at(level=level)
            for s, k, a in zip(segmentations, found, acts, strict=True)]  # fmt: skip


def activity_kinds(segmentations: Sequence[Segmentation]) -> list[np.ndarray | None]:
    """One array of activity kinds per take, consistent across them (:func:`core.activities.cluster` over every
    take's activities at once), numbered in the order the takes' activities come; None for a take made
    without activities."""
    if any(s.activities is None for s in segmentations):
        return [None] * len(segmentations)
    return _activities_across([s.activities.poses for s in segmentations])


def _activities_across(poses: Sequence[Sequence[np.ndarray]]) -> list[np.ndarray]:
    """One array of kinds per take for its activities' ``poses`` (columns in one order), clustered together."""
    found = activities.cluster([p for mine in poses for p in mine])
    return np.split(found, np.cumsum([len(mine) for mine in poses])[:-1])


def keeping_own(found: np.ndarray, own: np.ndarray, fresh: int) -> np.ndarray:
    """A take's kinds across takes (``found``) made to keep its own (``own``): the segments of one own kind
    all take the kind across takes most of them hold (ties: the smaller), and an own kind whose kind across
    takes another of the take's own kinds took first (the one with more segments) takes a new one, numbered
    from ``fresh``.  So a library never parts what the take's own kinds join, nor joins what they part: the
    take's JSON and the library say the same of it."""
    found, own = np.asarray(found, dtype=np.int64), np.asarray(own, dtype=np.int64)
    out = found.copy()
    taken: set[int] = set()
    counts = Counter(own.tolist())
    for k in sorted(counts, key=lambda k: (-counts[k], k)):
        mine = own == k
        held = Counter(found[mine].tolist())
        best = min(held, key=lambda x: (-held[x], x))
        if best in taken:
            best, fresh = fresh, fresh + 1
        taken.add(best)
        out[mine] = best
    return out


def group_paths(parts: Sequence[Part], variance: float, tolerance: float | None = None) -> list[np.ndarray]:
    """:func:`group` from what each take keeps of itself (:data:`Part`, :func:`part`), so a batch can group
    takes it segmented one by one, elsewhere."""
    return group_shared(shared_paths(parts, variance), tolerance)


def shared_paths(parts: Sequence[Part], variance: float) -> list[np.ndarray]:
    """Each take's segments' paths (``parts`` as :func:`group_paths` takes them) in one space fitted to all,
    each where its take's mean pose lies (about the takes' mean): the same movement in a take that holds
    other work too lies where it lies in a take of it alone."""
    axes = kinds.shared_axes([(inner, basis) for inner, basis, *_ in parts], variance)
    middle = np.mean([centre for *_, centre in parts], axis=0)
    return [kinds.in_axes(np.asarray(P, dtype=float), basis, axes, centre - middle) for _, basis, P, centre in parts]


def group_shared(shared: Sequence[np.ndarray], tolerance: float | None = None) -> list[np.ndarray]:
    """One array of kinds per take, from its paths in one shared space (:func:`shared_paths`)."""
    takes = np.repeat(np.arange(len(shared)), [len(p) for p in shared])
    found = kinds.cluster(np.vstack(shared), kinds.LIBRARY_TOLERANCE if tolerance is None else tolerance, takes)
    return np.split(found, np.cumsum([len(p) for p in shared])[:-1])


def by_skeleton(
    parts: Sequence[Part],
    columns: Sequence[Sequence[Hashable]],
    variance: float,
    tolerance: float | None = None,
) -> tuple[list[np.ndarray], list[np.ndarray], list[int]]:
    """:func:`group_paths` for the takes of several skeletons (a batch over a folder): ``columns`` labels each
    take's feature columns (a bone and a channel).  Takes holding the same labels, in any order, are one
    skeleton and share one set of kinds; takes of two skeletons never share a kind, as their columns hold
    other rotations.  Returns per take its kinds (numbered on from one skeleton to the next), its paths in its
    skeleton's shared space, and its skeleton's number.  Skeletons come in the order of their sorted labels
    and each is read in the order of its takes' smallest labelling, so nothing depends on the order of the
    takes."""
    labels = [tuple(c) for c in columns]
    out: list[np.ndarray] = [np.empty(0, dtype=np.int64)] * len(parts)
    shared: list[np.ndarray] = [np.empty((0, 0))] * len(parts)
    skeleton = [0] * len(parts)
    offset = 0
    for number, (takes, order) in enumerate(skeletons(labels)):
        aligned = []
        for i in takes:  # each take's components and mean pose over the columns in ``order``
            inner, basis, P, centre = parts[i]
            at = in_order(labels[i], order) if labels[i] != order else slice(None)
            aligned.append((inner, basis[:, at], P, np.asarray(centre)[at]))
        paths = shared_paths(aligned, variance)
        found = group_shared(paths, tolerance)
        for i, k, p in zip(takes, found, paths, strict=True):
            out[i], shared[i], skeleton[i] = k + offset, p, number
        offset += 1 + max((int(k.max()) for k in found if len(k)), default=-1)
    return out, shared, skeleton


def skeletons(columns: Sequence[Sequence[Hashable]]) -> list[tuple[list[int], tuple]]:
    """The takes of each skeleton (those whose ``columns`` hold the same labels, in any order) and the order its
    columns are read in (its takes' smallest labelling), skeletons in the order of their sorted labels."""
    labels = [tuple(c) for c in columns]
    members: dict[tuple, list[int]] = {}
    for i, c in enumerate(labels):
        members.setdefault(tuple(sorted(c)), []).append(i)
    return [(members[key], min(labels[i] for i in members[key])) for key in sorted(members)]


def activity_kinds_by_skeleton(poses: Sequence[Sequence[np.ndarray]],
                               columns: Sequence[Sequence[Hashable]]) -> list[np.ndarray]:  # fmt: skip
    """:func:`activity_kinds` for takes given by their activities' poses (every feature column; a batch keeps
    :func:`core.activities.sampled`) and their columns' labels: the activities of one skeleton's takes are
    given one set of kinds, as *Group Takes* gives them; two skeletons never share a kind."""
    labels = [tuple(c) for c in columns]
    out: list[np.ndarray] = [np.empty(0, dtype=np.int64)] * len(poses)
    offset = 0
    for takes, order in skeletons(labels):
        aligned = [[np.asarray(p, dtype=float)[:, in_order(labels[i], order)] for p in poses[i]] for i in takes]
        found = _activities_across(aligned)
        for i, k in zip(takes, found, strict=True):
            out[i] = k + offset
        offset += 1 + max((int(k.max()) for k in found if len(k)), default=-1)
    return out


def in_order(labels: Sequence[Hashable], order: Sequence[Hashable]) -> list[int]:
    """Where each label of ``order`` lies in ``labels`` (the same labels in another order): the columns of a
    take whose bones come in another order, put in ``order``."""
    where = {label: j for j, label in enumerate(labels)}
    return [where[label] for label in order]
