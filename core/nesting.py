"""Nested repetitions: blocks of one movement's repetitions that themselves repeat, the saw strokes of a slice of bread.

A bout's repetitions come in blocks, each ended by a move: a repetition that
is not the bout's movement (the knife taken back and along the loaf), or one
lasting longer than the bout allows.  Consecutive bouts are blocks of one
work when the body does not rest between them (hold still for longer than a
block lasts) and their repetitions are one movement about as long.  Three or
more blocks in a row, each of two repetitions or more, are one bout at the
coarser scale when every move comes back to one pose that the blocks' own
movement never passes: each repetition is a block and the move before it,
starting where the body leaves that pose.
That is the unit people label (a slice, not each stroke), so the repetition
level cuts it by default and each stroke at a finer granularity.  A bout
beside it that the periods already read at that scale joins it, cut at the
same pose.

Nothing here is a constant of its own: a repetition lasts longer than its
bout allows, and repetitions are about as long, by the factors a bout's
repetitions keep (:data:`core.repetitions.DURATION` and ``STEADY``), and two
paths are one movement, or a pose one pose, within the kinds' tolerance
(:data:`core.kinds.TOLERANCE`).
"""

from __future__ import annotations

import itertools

import numpy as np

from . import kinds
from .baselines import runs

Bouts = list[list[tuple[int, int]]]


Block = tuple[list[tuple[int, int]], tuple[int, int] | None]


def _blocks(Y: np.ndarray, reps: list[tuple[int, int]], longest: float) -> list[Block]:
    """A bout's repetitions (row ranges) in blocks, each with the move that ends it (None: the bout's last
    block): a repetition that is not the bout's movement (farther than the kinds' tolerance from its medoid
    repetition, the knife taken back and along the loaf in the time of a stroke), or the part past the bout's
    median of one lasting more than ``longest`` times that median."""
    typical = _typical(reps)
    unlike = kinds.from_medoid(kinds.paths(Y, reps)) > kinds.TOLERANCE
    out, block = [], []
    for (a, b), other in zip(reps, unlike, strict=True):
        if other and (block or out):  # a move, or more of the one before
            if block:
                out.append((block, (a, b)))
            else:
                out[-1] = (out[-1][0], (out[-1][1][0], b))
            block = []
            continue
        block.append((a, b))
        if b - a > longest * typical:
            out.append((block, (a + round(typical), b)))
            block = []
    if block:
        out.append((block, None))
    return out


def _holds(still: np.ndarray, rows: float) -> bool:
    """Whether the body holds still (``still`` per row) for longer than ``rows`` in a row: a rest between sets,
    held longer than a block of repetitions lasts, and not a move between blocks."""
    return any(b - a + 1 > rows for a, b in runs(still))


def _span(reps: list[tuple[int, int]]) -> int:
    """How long a block of repetitions lasts (rows, first start to last end)."""
    return reps[-1][1] - reps[0][0]


def _typical(reps: list[tuple[int, int]]) -> float:
    """How long a bout's repetitions last (rows, the median)."""
    return float(np.median([b - a for a, b in reps]))


def _even(reps: list[tuple[int, int]], steady: float) -> bool:
    """Whether every repetition lasts within ``steady`` times the median, longer or shorter."""
    lengths = np.array([b - a for a, b in reps], dtype=float)
    typical = float(np.median(lengths))
    return bool(((lengths * steady >= typical) & (lengths <= steady * typical)).all())


def _middle(reps: list[tuple[int, int]]) -> tuple[int, int]:
    """A bout's middle repetition: the one least likely to hold a move besides the movement."""
    return reps[len(reps) // 2]


def _one_movement(Y: np.ndarray, rows: np.ndarray, before: tuple[int, int], after: tuple[int, int]) -> bool:
    """Whether two repetitions (row ranges) are of one movement, whichever point of its cycle each starts at:
    ``after`` read from each primitive boundary inside it (``rows``) for as long, within the kinds' tolerance
    of ``before``."""
    a, b = after
    starts = [a, *_between(rows, a, b).tolist()]
    shifted = [(s, s + b - a) for s in starts if s + b - a < len(Y)]
    P = kinds.paths(Y, [before, *shifted])
    size = kinds.scales(P)
    return any(float(kinds.apart(P[[0, i]], 1, size[[0, i]])[0]) <= kinds.TOLERANCE for i in range(1, len(P)))


def coarser(found: Bouts, Y: np.ndarray, speed: np.ndarray, resting: float, rows: np.ndarray,
            duration: tuple[float, float], steady: float, min_repeats: int) -> Bouts:  # fmt: skip
    """``found`` (bouts of row ranges, in take order) with each run of bouts whose blocks repeat (see the
    module) read as one bout a block at a time: the coarser scale.  ``Y``: the rows the movements are compared
    in; ``speed`` per row, a gap that stays slower than ``resting`` for longer than a block lasts being a rest,
    not a move between blocks; ``rows``: the primitive boundaries (and the take's last row), where each block's
    repetition starts."""
    out: list[tuple[list[tuple[int, int]], np.ndarray | None]] = []
    run: Bouts = []

    def close(after: int) -> None:
        before = out[-1][0][-1][1] if out else 0
        nested = _nested(run, Y, rows, (before, after), duration, steady, min_repeats)
        out.extend([nested] if nested else [(reps, None) for reps in run])
        run.clear()

    for reps in found:
        if run:
            gap = (run[-1][-1][1], reps[0][0])
            alike = _steady(run[-1], reps, duration) and _one_movement(Y, rows, _middle(run[-1]), _middle(reps))
            # an empty gap: the move between is inside a repetition of one bout; a rest: the bouts are sets
            if not alike or _holds(speed[gap[0] : gap[1]] < resting, _span(_blocks(Y, run[-1], duration[1])[-1][0])):
                close(reps[0][0])
        run.append(reps)
    if run:
        close(int(rows[-1]))
    return _joined(out, Y, speed, resting, rows, duration, steady)


def _joined(found: list[tuple[list[tuple[int, int]], np.ndarray | None]], Y: np.ndarray, speed: np.ndarray,
            resting: float, rows: np.ndarray, duration: tuple[float, float], steady: float) -> Bouts:  # fmt: skip
    """The bouts, with a bout read at the coarser scale and one beside it that is the same movement at that
    scale already (no rest between, one movement, as long) as one bout, the other's cuts moved to the primitive
    boundary nearest the pose the coarser one starts from, within half a repetition."""
    out: list[tuple[list[tuple[int, int]], np.ndarray | None]] = []
    for reps, pose in found:
        if out and (out[-1][1] is None) != (pose is None):
            before, shared = out[-1]
            shared = pose if shared is None else shared
            gap = speed[before[-1][1] : reps[0][0]] < resting
            if (not _holds(gap, _typical(before)) and _steady(before, reps, duration)
                    and _one_movement(Y, rows, _middle(before), _middle(reps))):  # fmt: skip
                if pose is not None:
                    before = _rephased(Y, rows, before, shared)
                else:
                    reps = _rephased(Y, rows, reps, shared)
                cuts = sorted({*[a for a, _ in before], *[a for a, _ in reps], reps[-1][1]})
                joined = list(itertools.pairwise(cuts))
                if _even(joined, steady):
                    out[-1] = (joined, shared)
                    continue
        out.append((reps, pose))
    return [reps for reps, _ in out]


def _rephased(Y: np.ndarray, rows: np.ndarray, reps: list[tuple[int, int]], pose: np.ndarray) -> list[tuple[int, int]]:
    """A bout's repetitions with each cut moved to the primitive boundary (``rows``) nearest ``pose`` within
    half a repetition of it."""
    half = _typical(reps) / 2
    cuts = [a for a, _ in reps] + [reps[-1][1]]
    moved = []
    for c in cuts:
        near = rows[np.abs(rows - c) <= half]
        moved.append(_nearest(Y, near, pose) if near.size else c)
    moved = sorted(set(moved))
    return list(itertools.pairwise(moved))


def _between(rows: np.ndarray, lo: int, hi: int) -> np.ndarray:
    """The primitive boundaries (``rows``) strictly between rows ``lo`` and ``hi``: a move's, without the ends of
    the blocks beside it."""
    return rows[(rows > lo) & (rows < hi)]


def _candidates(rows: np.ndarray, lo: int, hi: int) -> np.ndarray:
    """Where a move (rows ``lo`` to ``hi``) may start a repetition: the primitive boundaries (``rows``) inside
    it, or where the body passes through without one, every row inside it (its ends are the blocks')."""
    inside = _between(rows, lo, hi)
    return inside if inside.size else np.arange(lo + 1, max(hi, lo + 2))


def _returns(Y: np.ndarray, moves: list[np.ndarray]) -> tuple[list[int], np.ndarray]:
    """The pose the moves share (the one of all their primitive boundaries whose pose lies nearest, summed over
    the moves, the nearest of each: where the body comes back to between blocks), and in each move the boundary
    nearest it (the later on ties, where the body leaves it)."""
    every = np.concatenate(moves)
    cost = sum(np.linalg.norm(Y[every][:, None] - Y[move][None], axis=2).min(axis=1) for move in moves)
    shared = Y[every[int(np.argmin(cost))]]
    return [_nearest(Y, move, shared) for move in moves], shared


def _nearest(Y: np.ndarray, rows: np.ndarray, pose: np.ndarray) -> int:
    """The row of ``rows`` whose pose lies nearest ``pose`` (the later on ties)."""
    return int(rows[::-1][np.argmin(np.linalg.norm(Y[rows[::-1]] - pose, axis=1))])


def _steady(before: list[tuple[int, int]], after: list[tuple[int, int]], duration: tuple[float, float]) -> bool:
    """Whether two bouts' repetitions last about as long (their medians within ``duration`` of each other)."""
    ratio = _typical(after) / _typical(before)
    return duration[0] <= ratio <= duration[1]


def _nested(run: Bouts, Y: np.ndarray, rows: np.ndarray, bounds: tuple[int, int], duration: tuple[float, float],
            steady: float, min_repeats: int) -> tuple[list[tuple[int, int]], np.ndarray] | None:  # fmt: skip
    """The bouts of ``run`` (consecutive, one movement, a move between each two) as one bout a block at a time
    and the pose each repetition starts from, or None when its blocks do not repeat: fewer than three, one of
    fewer than ``min_repeats`` repetitions, a move that does not come back within the kinds' tolerance of the
    shared pose, a shared pose the blocks' own movement passes within that of (the moves do not leave it: odd
    repetitions of one movement, not moves between blocks), or a repetition lasting more than ``steady`` times
    longer or shorter than the median.

    Each repetition starts in the move before its block, where the body comes back to the pose the moves share
    (:func:`_returns`), the first within as long a move before its block and the last ends within as long a
    move after it, inside ``bounds`` (the bouts beside the run)."""
    if sum(len(reps) for reps in run) < 3 * min_repeats:
        return None
    blocks: list[Block] = []
    for i, reps in enumerate(run):
        mine = _blocks(Y, reps, duration[1])
        if blocks and blocks[-1][1] is None:  # no move from the bout before: its last block goes on in this one
            mine[0] = (blocks.pop()[0] + mine[0][0], mine[0][1])
        if i + 1 < len(run) and run[i + 1][0][0] > reps[-1][1]:  # the last block ends with the move to the next
            mine[-1] = (mine[-1][0], (reps[-1][1], run[i + 1][0][0]))
        blocks += mine
    if len(blocks) < 3 or any(len(block) < min_repeats for block, _ in blocks):
        return None
    if any(move is None for _, move in blocks[:-1]):
        return None
    moves = [_candidates(rows, *move) for _, move in blocks[:-1]]
    heads, shared = _returns(Y, moves)
    first, last = blocks[0][0][0][0], blocks[-1][0][-1][1]
    reps = list(zip([first, *heads], [*heads, last], strict=True))
    near = kinds.TOLERANCE * float(np.median(kinds.sizes(kinds.paths(Y, reps))))  # "about one pose"
    if (np.linalg.norm(Y[heads] - shared, axis=1) > near).any():
        return None
    inside = np.concatenate([np.arange(block[0][0], block[-1][1] + 1) for block, _ in blocks])
    if float(np.linalg.norm(Y[inside] - shared, axis=1).min()) <= near:  # the moves do not leave the movement
        return None
    # the first starts, and the last ends, where the body is at that pose within as long a move beside its block
    span = round(float(np.median([b - a for _, (a, b) in blocks[:-1]])))
    ends = [_between(rows, max(bounds[0], first - span) - 1, first),
            _between(rows, last, min(bounds[1], last + span) + 1)]  # fmt: skip
    for k, (at, own) in enumerate(zip(ends, (first, last), strict=True)):
        best = _nearest(Y, at, shared) if at.size else own
        ends[k] = best if float(np.linalg.norm(Y[best] - shared)) <= near else own
    reps = list(itertools.pairwise([ends[0], *heads, ends[1]]))
    return (reps, shared) if _even(reps, steady) else None
