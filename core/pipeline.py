"""The whole pipeline: filter, reduce, segment (steps 2-5 of the paper), and granularity after the fact."""

from __future__ import annotations

import dataclasses
import itertools
import time
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import activities, baselines, hcc, hccplus, kinds, repetitions, tempo
from . import mirror as _mirror
from .checks import as_trajectory, check_fps
from .cosine import adjacent
from .pca import reduce
from .settings import DEFAULT_MERGE_ANGLE, Settings, angle


@dataclass(frozen=True)
class Segmentation:
    """Boundaries of one take, how strong each is, and what it took to find them.

    ``boundaries`` and ``segments`` are 0-based rows of the features;
    ``boundary_frames`` and ``segment_frames`` the same in the caller's frame
    numbers (``first_frame`` + row).
    """

    boundaries: np.ndarray
    #: per boundary, in degrees: for HCC and HCC+ the granularity (merge angle) above which it disappears (for
    #: HCC+ a dip's lies below 90, a rest's from 90 to 180, the take's longest rest's 180: never); for the
    #: baselines the angle between the least-squares directions on either side
    strengths: np.ndarray
    frames: int
    fps: float
    settings: Settings
    components: int
    explained_variance: float
    timings: dict[str, float] = field(default_factory=dict)
    trajectory: np.ndarray | None = field(default=None, repr=False)
    #: HCC's or HCC+'s level of every row (cosine distance, see :func:`core.hcc.levels`); None for the baselines
    levels: np.ndarray | None = field(default=None, repr=False)
    first_frame: int = 0
    #: the highest low-pass cutoff used (Hz): ``settings.cutoff_hz``, or for HCC+ where a window of the take
    #: has a faster rhythm, :data:`core.tempo.TEMPO_FACTOR` x its tempo (:func:`core.tempo.cutoffs`)
    cutoff_hz: float = 0.0
    #: the filtered rows about their mean pose on nearly every principal component (frames x components, see
    #: :data:`core.pca.DETAIL_VARIANCE`), without the columns that turn with the heading when the take says which
    #: (``segment(..., heading=...)``): what kinds across takes are read in
    detail: np.ndarray | None = field(default=None, repr=False)
    #: the components the detail is in (components x feature columns)
    basis: np.ndarray | None = field(default=None, repr=False)
    #: the filtered rows' mean pose (feature columns), which the trajectory and the detail are about: where the
    #: take lies, so that takes of other work are compared where they are (:func:`core.group`)
    centre: np.ndarray | None = field(default=None, repr=False)
    #: the kinds :func:`core.group` gave this take's primitives, with the primitive boundaries they were given
    #: for, and the patterns of kinds numbered across the takes grouped (:func:`core.grouping.grouped`): used in
    #: place of the take's own kinds while the primitives are those
    grouped: tuple[np.ndarray, np.ndarray, tuple[tuple[int, ...], ...]] | None = field(default=None, repr=False)
    #: per segment: its kind (segments that look alike share one; at the repetition level, segments holding
    #: the same sequence of primitive kinds, every repetition of a bout the sequence most of them hold), see
    #: :mod:`core.kinds`
    kinds: np.ndarray = field(default_factory=lambda: np.zeros(1, dtype=np.int64))
    #: at the repetition level, the primitive kinds each kind of segment holds, by its number; empty at the
    #: primitive level
    patterns: tuple[tuple[int, ...], ...] = ()
    #: per segment: the bout of repetitions it is (or, at the primitive level, lies in) part of; -1: none
    bouts: np.ndarray = field(default_factory=lambda: np.full(1, -1))
    #: per segment: the number (from 1) of the repetition it is or lies in, within its bout; 0: none
    repetitions: np.ndarray = field(default_factory=lambda: np.zeros(1, dtype=np.int64))
    #: per segment: whether the repetition it is (or lies in) is a loop, its last pose back at its first
    loops: np.ndarray = field(default_factory=lambda: np.zeros(1, dtype=bool))
    #: the filtered rows on the principal components of every column but those that turn with the body's heading
    #: (``segment(..., heading=...)``: a root bone's rotation), where a take's kinds are read, so the same
    #: movement facing another way is one kind; None: the trajectory
    kinds_space: np.ndarray | None = field(default=None, repr=False)
    #: the same rows mirrored left for right (``segment(..., mirror=...)``), in the same components: where a
    #: movement's other side is found, as a twist to the right is the mirror of one to the left; None: no mirror
    mirrored_space: np.ndarray | None = field(default=None, repr=False)
    #: the take's activities (:mod:`core.activities`), found once from the filtered rows: the activity level's
    #: cuts, whatever the granularity
    activities: activities.Activities | None = field(default=None, repr=False)
    #: the activities' kinds across the takes grouped (:func:`core.grouping.grouped`), in place of the take's own
    grouped_activities: np.ndarray | None = field(default=None, repr=False)

    @property
    def method(self) -> str:
        return self.settings.method

    @property
    def level(self) -> str:
        return self.settings.level

    @property
    def repetition_count(self) -> int:
        """How many repetitions the take holds, in every bout (counted once each, at either level)."""
        return len({(b, n) for b, n in zip(self.bouts.tolist(), self.repetitions.tolist(), strict=True) if n})

    @property
    def loop_count(self) -> int:
        """How many of the take's repetitions are loops."""
        rows = zip(self.bouts.tolist(), self.repetitions.tolist(), self.loops.tolist(), strict=True)
        return len({(b, n) for b, n, loop in rows if n and loop})

    @property
    def boundary_frames(self) -> np.ndarray:
        """Boundaries as frame numbers (``first_frame`` + row)."""
        return self.boundaries + self.first_frame

    @property
    def segments(self) -> list[tuple[int, int]]:
        """``(start, end)`` rows (0-based) covering every row; neighbours share their boundary row."""
        edges = [0, *self.boundaries.tolist(), self.frames - 1]
        return list(itertools.pairwise(edges))

    @property
    def segment_frames(self) -> list[tuple[int, int]]:
        """:attr:`segments` as frame numbers."""
        return [(a + self.first_frame, b + self.first_frame) for a, b in self.segments]

    def at(self, **changes: Any) -> Segmentation:
        """The same take at another ``merge_angle``, ``min_length`` or ``level``, without filtering or PCA
        again.

        HCC and HCC+ read their cached levels (no clustering at all); the
        baselines run again on the cached trajectory.
        """
        unknown = set(changes) - {"merge_angle", "min_length", "level"}
        if unknown:
            raise ValueError(
                f"only merge_angle, min_length and level can change after the fact, not {sorted(unknown)}"
            )
        settings = self.settings.replace(**changes)
        start = time.perf_counter()
        if settings.level == "activity":
            cut = _activities(self.activities, self.grouped_activities)
        else:
            rows, strengths, _ = _cuts(self.trajectory, self.fps, settings, self.levels)
            cut = _structure(self.trajectory, settings.level, rows, strengths, self.grouped, self.fps,
                             self.kinds_space, self.mirrored_space, self.activities, finer(settings))
        timings = {**self.timings, "granularity": time.perf_counter() - start}
        return dataclasses.replace(self, settings=settings, timings=timings, **cut)

    @property
    def kinds_shared(self) -> bool:
        """Whether the kinds given across takes (:meth:`with_kinds`) still name this take's segments: they do
        while its primitives are those they were given for; a granularity that cuts other primitives gives it
        its own kinds again."""
        if self.grouped is None:
            return False
        if self.level == "activity":
            return True
        rows, _, _ = _cuts(self.trajectory, self.fps, self.settings, self.levels)
        return bool(np.array_equal(self.grouped[0], rows))

    def with_kinds(self, kinds_of_primitives: np.ndarray, patterns: tuple[tuple[int, ...], ...] = ()) -> Segmentation:
        """This take with its primitives' kinds given (by :func:`core.group`), its repetitions found from them,
        and at the repetition level the kinds of ``patterns`` numbered as there (the takes of a library alike,
        :func:`core.grouping.grouped`).

        The kinds hold while the primitives stay the same (another level, the same granularity); a
        granularity that cuts other primitives gives the take its own kinds again."""
        prims = self.at(level="primitive")
        given = np.asarray(kinds_of_primitives, dtype=np.int64)
        if given.shape != (len(prims.segments),):
            raise ValueError(f"{given.size} kinds for {len(prims.segments)} primitives")
        grouped = (prims.boundaries.copy(), given, tuple(patterns))
        return dataclasses.replace(self, grouped=grouped).at(level=self.level)


def _method(Z: np.ndarray, fps: float, settings: Settings) -> np.ndarray:
    if settings.method == "velocity":
        return baselines.velocity_boundaries(Z)
    return baselines.curvature_boundaries(Z, fps)


#: a take whose reduced trajectory never moves faster than this (feature units per second: about 35 degrees
#: per second at one joint) holds still: every method finds no boundary in it, as sensor noise or the
#: filter's rounding only points anywhere.  Real takes peak at 2.7 or more, 1e-3 rad of per-channel jitter on
#: 160 channels at under 0.17 (bench/still.py)
STILL_SPEED = 0.4


def still(Z: np.ndarray, fps: float) -> bool:
    """Whether the take holds still: no motion, only noise (see :data:`STILL_SPEED`)."""
    return float(baselines.speed(Z).max()) * fps < STILL_SPEED


#: the methods whose every granularity is one comparison with their levels (see :func:`core.hcc.levels`)
HIERARCHIES = {"hcc": lambda Z, fps, settings: hcc.levels(Z),
               "hcc+": lambda Z, fps, settings: hccplus.levels(Z, fps, pause=settings.pause)}


def _cuts(
    Z: np.ndarray, fps: float, settings: Settings, levels: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Boundaries and strengths at ``settings``' granularity (and HCC's levels, computed when not given)."""
    if still(Z, fps):
        return np.empty(0, dtype=np.int64), np.empty(0), np.zeros(len(Z)) if settings.method in HIERARCHIES else None
    if settings.method in HIERARCHIES:
        if levels is None:
            levels = HIERARCHIES[settings.method](Z, fps, settings)
        rows = np.flatnonzero(levels > settings.threshold)
        strengths = angle(levels[rows])
    else:
        rows = _method(Z, fps, settings)
        strengths = turns(Z, rows)
    keep = shortest_first(rows, strengths, len(Z), settings.min_length * fps)
    return rows[keep], strengths[keep], levels


def turns(Z: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """Degrees between the least-squares directions of the segments meeting at each of ``rows``."""
    if rows.size == 0:
        return np.empty(0)
    return angle(adjacent(hcc.slopes(Z, [0, *rows.tolist(), len(Z) - 1])))


def shortest_first(rows: np.ndarray, strengths: np.ndarray, frames: int, min_frames: float) -> np.ndarray:
    """Which of ``rows`` stay once no primitive is shorter than ``min_frames`` (as a boolean mask).

    The shortest primitive goes first (the earliest on ties): of its two end
    boundaries the weaker is removed (the later on ties), and the take's own
    first and last rows never are.
    """
    keep = np.ones(len(rows), dtype=bool)
    if min_frames <= 0 or rows.size == 0:
        return keep
    edges = [0, *rows.tolist(), frames - 1]
    power = [np.inf, *strengths.tolist(), np.inf]
    index = [-1, *range(len(rows)), -1]
    while len(edges) > 2:
        lengths = np.diff(edges)
        i = int(np.argmin(lengths))
        if lengths[i] >= min_frames:
            break
        j = i if power[i] < power[i + 1] else i + 1
        keep[index[j]] = False
        del edges[j], power[j], index[j]
    return keep


def _structure(Z: np.ndarray, level: str, rows: np.ndarray, strengths: np.ndarray,
               grouped: tuple[np.ndarray, np.ndarray, tuple] | None = None,
               fps: float = 60.0, space: np.ndarray | None = None,
               mirrored: np.ndarray | None = None,
               found_activities: activities.Activities | None = None,
               finer: bool = False) -> dict[str, Any]:  # fmt: skip
    """The boundaries, strengths, kinds (and their patterns), bouts, repetition numbers and loops of a take at
    ``level``, from its primitive boundaries ``rows`` and their ``strengths`` (and kinds given for those
    primitives, with patterns numbered across takes); kinds read in ``space`` (default ``Z``), and, where the
    take has sides, its ``mirrored`` rows in the same components; bouts whose blocks repeat read a repetition at
    a time when ``finer`` (:func:`finer`), else a block at a time."""
    prims = list(itertools.pairwise([0, *rows.tolist(), len(Z) - 1]))
    space = Z if space is None else space
    paths = kinds.paths(space, prims)
    same = grouped is not None and np.array_equal(grouped[0], rows)
    kind = grouped[1] if same else kinds.cluster(paths)
    edges = [] if found_activities is None else [0, *found_activities.boundaries.tolist(), len(Z) - 1]
    found = repetitions.level(Z, prims, kind, strengths, paths, fps, space=space,
                              stretches=list(itertools.pairwise(edges)), mirrored=mirrored, finer=finer)
    if level == "primitive":  # each primitive in the segment of this level it starts in
        at = np.searchsorted(found.boundaries, [a for a, _ in prims], side="right")
        spread = {k: v[at] for k, v in
                  (("bouts", found.bouts), ("repetitions", found.numbers), ("loops", found.loops))}  # fmt: skip
        return {"boundaries": rows, "strengths": strengths, "kinds": kind, "patterns": (), **spread}
    held = [tuple(kind[f : f + c].tolist()) for f, c in zip(found.first.tolist(), found.count.tolist(), strict=True)]
    # a bout's repetitions are one kind, the pattern most of them hold: a primitive whose kind flickers
    # (a stroke a little longer than the rest) does not make its repetition another kind of repetition
    for b in set(found.bouts.tolist()) - {-1}:
        mine = np.flatnonzero(found.bouts == b).tolist()
        common = Counter(held[i] for i in mine).most_common(1)[0][0]  # ties: the one that comes first
        for i in mine:
            held[i] = common
    # numbered in the order they come, after those numbered across the takes of a library
    patterns = {h: i for i, h in enumerate(grouped[2] if same else ())}
    pattern = np.array([patterns.setdefault(h, len(patterns)) for h in held], dtype=np.int64)
    return {
        "boundaries": found.boundaries,
        "strengths": _strengths(Z, rows, strengths, found.boundaries),
        "kinds": pattern,
        "patterns": tuple(patterns),
        "bouts": found.bouts,
        "repetitions": found.numbers,
        "loops": found.loops,
    }


def finer(settings: Settings) -> bool:
    """Whether a granularity finer than its method's own is asked (HCC and HCC+): nested repetitions are then
    cut at every repetition of the finer scale (every saw stroke), not once a block (a slice)."""
    return settings.method in HIERARCHIES and settings.angle < DEFAULT_MERGE_ANGLE[settings.method]


def _strengths(Z: np.ndarray, rows: np.ndarray, strengths: np.ndarray, boundaries: np.ndarray) -> np.ndarray:
    """The strengths of a level's ``boundaries``: a primitive boundary's own (``rows``, ``strengths``), and
    for one a period placed between primitive boundaries the angle the way turns there (:func:`turns`)."""
    at = np.searchsorted(rows, boundaries)
    own = (at < len(rows)) & (rows[np.minimum(at, len(rows) - 1)] == boundaries)
    if own.all():
        return strengths[at]
    return np.where(own, strengths[np.minimum(at, len(rows) - 1)], turns(Z, boundaries))


def _activities(found: activities.Activities | None, grouped: np.ndarray | None = None) -> dict[str, Any]:
    """The activity level of a take from its activities (and their kinds across takes, when grouped): every
    activity a segment, its boundaries as strong as a take's longest rest (180 degrees)."""
    if found is None:
        raise ValueError("this segmentation has no activities (made by an older version): segment the take again")
    n = len(found.kinds)
    return {
        "boundaries": found.boundaries,
        "strengths": np.full(n - 1, 180.0),
        "kinds": found.kinds if grouped is None else grouped,
        "patterns": (),
        "bouts": np.full(n, -1),
        "repetitions": np.zeros(n, dtype=np.int64),
        "loops": np.zeros(n, dtype=bool),
    }


def segment(features: np.ndarray, fps: float, settings: Settings | None = None, *,
            heading: Sequence[int] | None = None, mirror: tuple[np.ndarray, np.ndarray] | None = None,
            **overrides: Any) -> Segmentation:  # fmt: skip
    """Segment a take given as feature rows (frames x dims) sampled at ``fps``.

    ``settings`` (default :class:`Settings`) with any field replaced by a
    keyword of the same name: ``segment(X, 120, method="hcc")``.  ``heading``:
    the columns that turn with the body's heading (a root bone's rotation, as
    the add-on reads it): the cuts read them, and the kinds are read without
    them (:attr:`Segmentation.kinds_space`), so a movement is one kind
    whichever way the body faces.  ``mirror``: each column's mirror left for
    right and its sign (:func:`core.mirror.of_columns`): a bout whose
    repetitions alternate sides (a twist left, then right) is found where one
    side's movement is the mirror of the next.
    """
    start = time.perf_counter()
    settings = (settings or Settings()).replace(**overrides)
    X = as_trajectory(features)
    fps = check_fps(fps)
    t0 = time.perf_counter()
    # channels that never change carry no motion (CMU files hold many): they
    # would filter to themselves and add no variance, so they are left out
    moving = np.flatnonzero((X != X[0]).any(axis=0))
    columns = X[:, moving] if moving.size else X[:, :1]
    row_cutoffs = tempo.per_row(columns, fps, settings)
    filtered, cutoff = tempo.filtered(columns, fps, settings, row_cutoffs)
    t1 = time.perf_counter()
    rhythms = tempo.rhythms(row_cutoffs, settings.cutoff_hz)
    reduction = reduce(filtered, settings.variance, rhythms)
    centre = X[0].astype(float)
    centre[moving if moving.size else [0]] = filtered.mean(axis=0)
    # kinds, a take's own and across takes, are read without the columns that turn with the heading
    kept = _without(moving, heading)
    faced = reduction if kept is None else reduce(filtered[:, kept], settings.variance, rhythms)
    space = None if kept is None else faced.Z
    columns = (moving if moving.size else np.array([0])) if kept is None else moving[kept]
    basis = np.zeros((faced.detail.shape[1], X.shape[1]))
    basis[:, columns] = faced.detail_axes
    mirrored = None if mirror is None else _mirrored(X, filtered, moving, kept, mirror, faced)
    t2 = time.perf_counter()
    rows, strengths, levels = _cuts(reduction.Z, fps, settings, None)
    t3 = time.perf_counter()
    found = activities.find(filtered, fps, X[0], moving if moving.size else np.array([0]), reduction.detail,
                            reduction.Z if space is None else space, mirrored)
    t4 = time.perf_counter()
    cut = (_activities(found) if settings.level == "activity" else
           _structure(reduction.Z, settings.level, rows, strengths, fps=fps, space=space, mirrored=mirrored,
                      found_activities=found, finer=finer(settings)))  # fmt: skip
    t5 = time.perf_counter()
    return Segmentation(
        **cut,
        cutoff_hz=cutoff,
        frames=X.shape[0],
        fps=fps,
        settings=settings,
        components=reduction.components,
        explained_variance=reduction.explained,
        timings={"lowpass": t1 - t0, "pca": t2 - t1, settings.method: t3 - t2, "activities": t4 - t3, "kinds": t5 - t4,
                 "total": t5 - start},
        trajectory=reduction.Z,
        levels=levels,
        detail=faced.detail,
        basis=basis,
        centre=centre,
        activities=found,
        kinds_space=space,
        mirrored_space=mirrored,
    )


def _without(moving: np.ndarray, heading: Sequence[int] | None) -> np.ndarray | None:
    """Which of the ``moving`` columns kinds are read in: all but ``heading`` (a mask over ``moving``), or None
    when no moving column is left out (or none would be left)."""
    if heading is None or not moving.size:
        return None
    keep = ~np.isin(moving, list(heading))
    return keep if keep.any() and not keep.all() else None


def _mirrored(X: np.ndarray, filtered: np.ndarray, moving: np.ndarray, kept: np.ndarray | None,
              mirror: tuple[np.ndarray, np.ndarray], faced: Any) -> np.ndarray | None:  # fmt: skip
    """The filtered rows mirrored left for right, on the components kinds are read in (``faced``, over the
    ``kept`` of the ``moving`` columns), about the unmirrored rows' mean: where the other side's movement lies."""
    source, sign = (np.asarray(a) for a in mirror)
    if source.shape != (X.shape[1],) or sign.shape != (X.shape[1],):
        raise ValueError(f"a mirror of {source.size} columns for features of {X.shape[1]}")
    if not moving.size or faced.axes is None:
        return None
    full = np.repeat(X[:1].astype(float), len(X), axis=0)
    full[:, moving] = filtered
    flipped = _mirror.apply(full, (source, sign))[:, moving]
    own = filtered
    if kept is not None:
        flipped, own = flipped[:, kept], own[:, kept]
    return (flipped - own.mean(axis=0)) @ faced.axes.T
