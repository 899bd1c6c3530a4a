"""Kinds: which primitives look alike, in one take or across many.

A primitive is described by its path through pose space, sampled at
:data:`POINTS` evenly spaced moments from its first row to its last, so the
same path at any tempo gives the same description.  Two paths are as far
apart as the larger of two distances: the root-mean-square one over the
moments, and how far apart their first or their last moments lie.  A
primitive goes from one pose to another, and two that leave from or arrive
at poses far apart are not alike however close their ways run between (on
pick-and-place, moving the box along the table and moving the hand down to
rest leave from one pose and part only at the end).  Two primitives are of a
kind when complete linkage over that distance, as a share of the larger
path's size (how far it travels from its start), joins them below
:data:`TOLERANCE`, so the number of kinds is chosen by the take itself,
small changes of amplitude stay one kind, and a small stroke is told from
another small stroke as well as a large reach from another.

Across takes (:func:`core.group`) the paths are read in each take's detail,
nearly every principal component of it (:data:`core.pca.DETAIL_VARIANCE`),
put into one space for all the takes: what tells two movements apart may lie
in components one take's own share drops, as the other takes move there
(on pick-and-place, subject 2's six movements: ARI 0.828 in the takes' own
components, 0.967 in their detail).  Their tolerance is its own
(:data:`LIBRARY_TOLERANCE`), chosen on people, where a take's is chosen on
repeated work.  Each take's paths lie where its mean pose lies, so the same
movement in takes of other work is compared where it is.  And a movement can
part by take alone, a person's posture drifting between recordings, where
complete linkage, which keeps a take's own movements apart, cannot join it:
two kinds that never meet in one take join when their paths lie within the
tolerance on average, as average linkage joins (on pick-and-place, the six
movements: subject 1 0.783 -> 0.895, both people 0.703 -> 0.872, subject 2
0.967 as before).

Complete linkage is quadratic, so above :data:`EXACT_UP_TO` paths, near-identical
ones (repeated work holds many) are first gathered into leaders a quarter of
the tolerance apart, and the linkage runs over the leaders (bench/speed.py:
10,000 primitives in seconds, under 100 MB).  Up to that many (every take but
the longest; a library of a few dozen takes) the linkage runs over every
path, as a leader stands for paths up to a quarter of the tolerance from it
(in the takes' own components that slack had lowered subject 2's ARI from
0.826 to 0.756; in their detail it changes neither person's).  The paths
are visited in an order fixed by their values, so the kinds do not depend on
the order of the takes.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.cluster import hierarchy
from scipy.spatial.distance import pdist, squareform

from .pca import kept

#: moments each primitive's path is sampled at
POINTS = 8
#: paths of one take closer than this share of the larger one's size are of a kind: the value with the best
#: worst repeated-work regime on the tuning seeds, what a take's kinds are for (its repetitions;
#: bench/repetitions.py, ``tolerance_table``: 0.923, against 0.917 at 0.35 and 0.4, 0.914 at 0.47, 0.901 at 0.55)
TOLERANCE = 0.5
#: the same across takes (:func:`core.group`), where kinds are read in each take's detail
#: (:data:`core.pca.DETAIL_VARIANCE`) and kinds that never meet in one take join within it on average: the middle
#: of the values where both labelled pick-and-place people score their best or near it (0.4-0.46: subject 1
#: 0.856-0.895, subject 2 0.967 over the six movements), as from 0.47 both fall (0.719 and 0.797) and below 0.4
#: subject 1 does (0.724 at 0.35); subject 1 alone picks 0.44-0.46, where subject 2 scores its best, and subject 2
#: alone scores the same anywhere in 0.3-0.46 (bench/repetitions.py, ``tolerance_table``)
LIBRARY_TOLERANCE = 0.44
#: a path's size counts as at least this share of the take's median size: holds are alike by where they are
FLOOR = 0.1
#: complete linkage over every path up to this many (0.1 s for 2,000 on a 2-core machine); over leaders above
EXACT_UP_TO = 2000
#: leaders gather paths within this share of the tolerance before the linkage
LEADER_SHARE = 0.25
#: paths compared with the leaders at a time while gathering
BLOCK = 256


def paths(Y: np.ndarray, segments: Sequence[tuple[int, int]]) -> np.ndarray:
    """Each segment's path through ``Y`` (frames x dims), sampled at :data:`POINTS` moments: segments x
    (POINTS x dims), linearly interpolated between rows."""
    if len(segments) == 0:
        return np.empty((0, POINTS * Y.shape[1]))
    ends = np.asarray(segments, dtype=float)
    t = ends[:, :1] + (ends[:, 1:] - ends[:, :1]) * np.linspace(0.0, 1.0, POINTS)
    low = np.floor(t).astype(np.int64)
    high = np.minimum(low + 1, len(Y) - 1)
    w = (t - low)[..., None]
    return ((1 - w) * Y[low] + w * Y[high]).reshape(len(segments), -1)


def sizes(P: np.ndarray) -> np.ndarray:
    """How far each path travels from its start: the largest distance of a moment from the first."""
    if len(P) == 0:
        return np.empty(0)
    pts = P.reshape(len(P), POINTS, -1)
    return np.linalg.norm(pts - pts[:, :1], axis=2).max(axis=1)


def _visiting_order(P: np.ndarray) -> np.ndarray:
    """The paths by their distance from the mean path: fixed by the values, whatever order the takes come in
    and whichever sign the principal components take."""
    return np.argsort(np.linalg.norm(P - P.mean(axis=0), axis=1), kind="stable")


def _leaders(P: np.ndarray, size: np.ndarray, radius: float, order: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Leaders (indices into ``P``) and each path's leader number: visited in ``order``, a path joins the
    nearest leader within ``radius`` (a share of the larger of the two sizes), else leads.

    The paths are compared with the leaders found before them :data:`BLOCK` at a time, and one by one only
    with the leaders found within their block."""
    leaders: list[int] = []
    owner = np.empty(len(P), dtype=np.int64)
    visit = order.tolist()
    for start in range(0, len(visit), BLOCK):
        block = visit[start : start + BLOCK]
        before = len(leaders)
        if before:
            old = np.array(leaders)
            d = _distances(P[old], P[block]) / np.maximum(size[old][:, None], size[block][None])
            nearest, gap = d.argmin(axis=0), d.min(axis=0)
        for n, i in enumerate(block):
            best, where = (float(gap[n]), int(nearest[n])) if before else (np.inf, -1)
            if len(leaders) > before:
                new = np.array(leaders[before:])
                d_new = _distance(P[new], P[i]) / np.maximum(size[new], size[i])
                j = int(np.argmin(d_new))
                if d_new[j] < best:
                    best, where = float(d_new[j]), before + j
            if best <= radius:
                owner[i] = where
            else:
                owner[i] = len(leaders)
                leaders.append(i)
    return np.array(leaders, dtype=np.int64), owner


def _distances(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """:func:`_distance` between every row of ``A`` and every row of ``B`` (``len(A) x len(B)``), from their
    products (one matrix product each for the whole paths and their ends, not a difference per pair)."""
    d = A.shape[1] // POINTS

    def square(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return np.maximum((a * a).sum(axis=1)[:, None] + (b * b).sum(axis=1)[None] - 2 * a @ b.T, 0.0)

    ends = np.maximum(square(A[:, :d], B[:, :d]), square(A[:, -d:], B[:, -d:]))
    return np.sqrt(np.maximum(square(A, B), POINTS * ends))


def _dissimilarities(P: np.ndarray, size: np.ndarray) -> np.ndarray:
    """Condensed :func:`_distance` between the paths, each over the larger of the two paths' sizes."""
    d = P.shape[1] // POINTS
    ends = np.maximum(pdist(P[:, :d]), pdist(P[:, -d:]))
    out = np.maximum(pdist(P), np.sqrt(POINTS) * ends)
    at = 0
    for i in range(len(P) - 1):
        row = slice(at, at + len(P) - 1 - i)
        out[row] /= np.maximum(size[i], size[i + 1 :])
        at = row.stop
    return out


def cluster(P: np.ndarray, tolerance: float | None = None, takes: np.ndarray | None = None) -> np.ndarray:
    """One kind per path in ``P`` (rows of :func:`paths`), numbered from the largest kind down (ties: the kind
    nearest the mean path first).

    ``takes``: each path's take, when the paths are of many (:func:`core.group`); kinds that never meet in one
    take then join when their paths lie within the tolerance on average (:func:`_join_apart`)."""
    n = len(P)
    if n == 0:
        return np.empty(0, dtype=np.int64)
    tolerance = TOLERANCE if tolerance is None else tolerance
    if float(np.median(sizes(P))) <= 0:
        return np.zeros(n, dtype=np.int64)
    # the paths' distance (:func:`_distance`) as a share of the larger path's size
    size = scales(P)
    order = _visiting_order(P)
    if n > EXACT_UP_TO:
        leaders, owner = _leaders(P, size, LEADER_SHARE * tolerance, order)
    else:  # every path leads, in the order of its values, so that ties break alike whatever the takes' order
        leaders = order
        owner = np.empty(n, dtype=np.int64)
        owner[leaders] = np.arange(n)
    if len(leaders) == 1:
        group = np.zeros(1, dtype=np.int64)
    else:
        apart_ = _dissimilarities(P[leaders], size[leaders])
        group = hierarchy.fcluster(hierarchy.linkage(apart_, "complete"), tolerance, criterion="distance") - 1
        if takes is not None:
            group = _join_apart(group, owner, np.asarray(takes, dtype=np.int64), apart_, tolerance)
    raw = group[owner]
    counts = np.bincount(raw)
    first = np.full(len(counts), n)
    np.minimum.at(first, raw, np.argsort(order))
    rank = np.lexsort((first, -counts))
    number = np.empty(len(counts), dtype=np.int64)
    number[rank] = np.arange(len(counts))
    return number[raw]


def _join_apart(group: np.ndarray, owner: np.ndarray, takes: np.ndarray, apart_: np.ndarray,
                tolerance: float) -> np.ndarray:  # fmt: skip
    """``group`` (a kind per leader; ``owner``: each path's leader, ``takes``: its take) with the kinds joined
    that never meet in one take and whose paths lie within ``tolerance`` of each other on average (over every
    two of their paths, a leader standing for the paths it leads; ``apart_``: the leaders' condensed
    dissimilarities), the nearest two first, as average linkage joins.  Complete linkage keeps a take's own
    movements apart, but across takes a movement can part by take alone (a person's posture drifting between
    recordings) and it cannot join those parts; two kinds that meet in a take stay apart however near."""
    k, leaders = int(group.max()) + 1, len(group)
    weight = np.bincount(owner, minlength=leaders).astype(float)
    total = np.zeros((k, k))  # the sum of the dissimilarities between every two kinds' paths
    at = 0
    for i in range(leaders - 1):
        row = apart_[at : at + leaders - 1 - i]
        at += leaders - 1 - i
        total[group[i]] += weight[i] * np.bincount(group[i + 1 :], weights=row * weight[i + 1 :], minlength=k)
    total += total.T
    count = np.bincount(group, weights=weight, minlength=k)
    met = np.zeros((k, int(takes.max()) + 1), dtype=bool)  # the takes each kind has paths in
    met[group[owner], takes] = True
    with np.errstate(invalid="ignore"):
        cost = total / np.outer(count, count)
    cost[met.astype(np.int64) @ met.T.astype(np.int64) > 0] = np.inf  # kinds that meet, and each with itself
    into = np.arange(k)
    while True:
        a, b = divmod(int(np.argmin(cost)), k)
        if not cost[a, b] <= tolerance:
            return into[group]
        total[a] += total[b]
        total[:, a] += total[:, b]
        count[a] += count[b]
        met[a] |= met[b]
        into[into == b] = a
        cost[a] = total[a] / (count[a] * count)
        cost[a, (met & met[a]).any(axis=1) | (into != np.arange(k))] = np.inf
        cost[:, a] = cost[a]
        cost[b] = cost[:, b] = np.inf


def apart(P: np.ndarray, lag: int, size: np.ndarray | None = None) -> np.ndarray:
    """:func:`cluster`'s dissimilarity between each path of ``P`` (one take's, in order) and the one ``lag``
    after it (``len(P) - lag`` values): what a repetition's period is read from, without the whole matrix
    (``size``: the paths' :func:`scales`, when the caller has them for a larger set of paths)."""
    if not 0 < lag < len(P):
        return np.empty(0)
    size = scales(P) if size is None else size
    return _distance(P[lag:], P[:-lag]) / np.maximum(size[lag:], size[:-lag])


def from_medoid(P: np.ndarray) -> np.ndarray:
    """:func:`cluster`'s dissimilarity of each path of ``P`` from their medoid (the path with the least summed
    dissimilarity to the others): how far each repetition of a bout strays from the bout's movement."""
    if len(P) < 2:
        return np.zeros(len(P))
    far = squareform(_dissimilarities(P, scales(P)))
    return far[int(np.argmin(far.sum(axis=1)))]


def _distance(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Row by row, how far apart two paths are: the larger of their distance over every moment and that of
    their first or their last moments, times the square root of :data:`POINTS` (over a path's
    :func:`scales`, the first is the root-mean-square distance as a share of its size, the second the ends'
    distance as a share of it)."""
    d = A.shape[-1] // POINTS
    square = (A - B) ** 2
    ends = np.maximum(square[..., :d].sum(axis=-1), square[..., -d:].sum(axis=-1))
    return np.sqrt(np.maximum(square.sum(axis=-1), POINTS * ends))


def scales(P: np.ndarray) -> np.ndarray:
    """Each path's size as the dissimilarities divide by: at least :data:`FLOOR` of the median, as a norm."""
    size = sizes(P)
    return np.maximum(size, max(FLOOR * float(np.median(size)), 1e-300)) * np.sqrt(POINTS)


def shared_axes(takes: Sequence[tuple[np.ndarray, np.ndarray]], variance: float) -> np.ndarray:
    """Principal axes (feature columns x components) fitted to many takes at once, from each take's scatter
    (``Z.T @ Z`` of its reduced trajectory, centred on its own mean pose) and the components it is in
    (k x feature columns, the same columns for every take): no take is filtered or stacked again."""
    widths = {basis.shape[1] for _, basis in takes}
    if len(widths) > 1:
        raise ValueError(
            f"takes to group must have the same feature columns (one skeleton), got widths {sorted(widths)}"
        )
    scatter = sum(basis.T @ inner @ basis for inner, basis in takes)
    _, power, Vt = np.linalg.svd(scatter, hermitian=True)
    k, _ = kept(power, variance)
    return Vt[:k].T


def shared_space(takes: Sequence[tuple[np.ndarray, np.ndarray, np.ndarray]], variance: float) -> list[np.ndarray]:
    """Each take's reduced trajectory ``Z`` (with its components ``basis`` and the mean pose it is about) in the
    axes of :func:`shared_axes`, where :func:`core.group` reads its paths."""
    axes = shared_axes([(Z.T @ Z, basis) for Z, basis, _ in takes], variance)
    middle = np.mean([centre for *_, centre in takes], axis=0)
    return [Z @ (basis @ axes) + (centre - middle) @ axes for Z, basis, centre in takes]


def in_axes(P: np.ndarray, basis: np.ndarray, axes: np.ndarray, offset: np.ndarray | None = None) -> np.ndarray:
    """Paths of one take's reduced space (rows of :func:`paths`) in shared ``axes``, moved by ``offset`` (feature
    columns: where the take's mean pose lies)."""
    k = basis.shape[0]
    moments = P.reshape(len(P), POINTS, k) @ (basis @ axes)
    if offset is not None:
        moments = moments + np.asarray(offset) @ axes
    return moments.reshape(len(P), -1)
