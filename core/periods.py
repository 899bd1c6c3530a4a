"""Periods: whether a stretch of motion comes back to itself, how often, and where each repetition starts.

A stretch is read at :data:`RATE_HZ` and compared with itself at every lag
(its autocorrelation, as a distance): ``unlike(L)`` is the root-mean-square
distance between the poses ``L`` apart, over that of two poses drawn at
random from the stretch, so 0 is a motion that repeats exactly every ``L``
and 1 one that never comes back.  Past the lag where the body has first
gone furthest from where it was, the nearest return is the period; the
stretch is a bout of repetitions when that return comes within
:data:`RETURN` and the stretch holds two periods.  Where the take has sides
(:mod:`core.mirror`) and its poses lie far from their own mirrors, they are
compared with the mirror of those ``L`` later as well: a twist to the left
comes back as the mirror of itself a twist later, and each side is a
repetition.

The first repetition starts at the strongest primitive boundary of the
bout's first period (where the body leaves the pose it keeps coming back
to); each next about a period on (:data:`DRIFT`), where the period of motion
after it is most like the one after the repetition's start (its mirror, side
by side), so the period may drift within the bout, and at the primitive
boundary within :data:`SNAP` of there when one lies so near.  The bout ends
where the motion a period on is as unlike as unrelated poses, or at the
stretch's ends, where a remainder shorter than a repetition joins the one
beside it: the lead-in to an exercise is part of its bout.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: the rate poses are compared at (Hz): a repetition of 0.4 s or more is read at four or more moments
RATE_HZ = 30.0
#: a stretch is a bout when it comes back within this share of the unrelated distance (1); and a movement has sides
#: when its poses lie further than this from their own mirrors (its mirror would not count as a return of it).
#: On ``cmu_exercises`` every labelled bout comes back within 0.78 but a jog at 0.85 and 1.8 s of a twist at 1.25;
#: the share of their frames inside bouts is at its most from 0.8 (0.847, the same to 1.0), where the out-of-sample
#: pick-and-place recordings, one task each, have 0.24 of theirs inside bouts (0.28 at 0.85, 0.33 at 1.0).  The
#: twists, toe touches and knee raises lie 0.99-1.61 from their mirrors, the jumping jacks, squats, arm circles and
#: jogs 0.12-0.62 (bench/periods.py)
RETURN = 0.8
#: the longest period read (seconds)
MAX_PERIOD_S = 12.0
#: a repetition lasts between these shares of the bout's period
DRIFT = (0.6, 1.4)
#: a repetition starts at a primitive boundary within this share of a period of where its way comes nearest
SNAP = 0.15


@dataclass(frozen=True)
class Period:
    """A stretch's period (rows), how near it comes back (``unlike``, 0-1), and whether each repetition is
    the mirror of the one before (one side, then the other)."""

    rows: float
    unlike: float
    mirrored: bool


def _unlike(A: np.ndarray, B: np.ndarray, most: int) -> np.ndarray:
    """``unlike`` at lags 1..``most`` (samples; 0: at lag 0 alone): poses ``A`` against ``B`` (``A`` or its
    mirror) a lag later."""
    centred = A - A.mean(axis=0)
    base = np.sqrt(2 * np.mean(np.sum(centred**2, axis=1)))
    if base <= 0:
        return np.ones(most)
    lags = range(1, most + 1) if most else [0]
    return np.array([np.sqrt(np.mean(np.sum((B[lag:] - A[: len(A) - lag]) ** 2, axis=1))) for lag in lags]) / base


def _past_first_peak(d: np.ndarray) -> int:
    """The index from which returns count: the first local maximum of ``d`` (the body has gone furthest)."""
    rising = np.flatnonzero((d[1:-1] >= d[:-2]) & (d[1:-1] >= d[2:]))
    return int(rising[0]) + 1 if rising.size else len(d)


def period(Y: np.ndarray, fps: float, mirrored: np.ndarray | None = None) -> Period | None:
    """The period of the stretch ``Y`` (rows at ``fps``; ``mirrored``: the same rows mirrored), or None when
    it does not come back within :data:`RETURN` or holds fewer than two periods."""
    step = max(1, round(fps / RATE_HZ))
    A = Y[::step]
    most = min(len(A) // 2, round(MAX_PERIOD_S * fps / step))
    if most < 2:
        return None
    same = _unlike(A, A, most)
    start = _past_first_peak(same)
    best = (float(same[start:].min()), int(np.argmin(same[start:])) + start, False) if start < most else None
    if mirrored is not None:
        B = mirrored[::step]
        other = _unlike(A, B, most)
        itself = float(_unlike(A, B, 0)[0])  # how far each pose lies from its own mirror
        # a movement with sides lies far from its mirror, and comes back as it a side later: by when it has
        # first gone furthest from itself (the other side), or half that
        first = start // 2
        side = int(np.argmin(other[first:])) + first if first < most else 0
        if itself > RETURN and first < most and (best is None or other[side] < best[0]):
            best = (float(other[side]), side, True)
    if best is None or best[0] > RETURN:
        return None
    lag = (best[1] + 1) * step
    if 2 * lag > len(Y):
        return None
    return Period(float(lag), best[0], best[2])


def starts(Y: np.ndarray, mirrored: np.ndarray | None, found: Period, rows: np.ndarray, strengths: np.ndarray,
           fps: float) -> list[int]:  # fmt: skip
    """The rows of ``Y`` (a bout's stretch at ``fps``) where each repetition starts and the last ends: from
    the strongest of the primitive boundaries ``rows`` (with their ``strengths``) in the first period, each
    next a period on (:data:`DRIFT`), where the period of motion after it is most like the one after the
    repetition's start (its mirror, when ``found.mirrored``), moved to a primitive boundary within
    :data:`SNAP` of it, to the stretch's ends; what is left at either end is one more repetition when it
    lasts about a period, and part of the repetition beside it when shorter (the bout spans its activity)."""
    if len(Y) < 2:
        return []
    step = max(1, round(fps / RATE_HZ))
    period = round(found.rows)
    first = np.flatnonzero(rows < period)
    at = [int(rows[first[np.argmax(strengths[first])]]) if first.size else 0]
    other = mirrored if (found.mirrored and mirrored is not None) else Y
    last = len(Y) - 1
    ahead = np.arange(0, period, step)  # the moments of a period compared
    base = np.sqrt(2 * np.mean(np.sum((Y[::step] - Y[::step].mean(axis=0)) ** 2, axis=1)))  # unrelated poses

    def unlike(t: int, lags: np.ndarray, sign: int) -> np.ndarray:
        """How unlike the period from ``t`` is the one from ``t + sign * lag``, for each lag (the other side's),
        over the moments of both inside the stretch."""
        there = t + sign * lags[:, None] + ahead[None]
        valid = (there <= last) & (t + ahead <= last)[None]
        a = Y[np.minimum(t + ahead, last)]
        b = other[np.clip(there, 0, last)]
        d = np.where(valid, np.sum((b - a[None]) ** 2, axis=2), 0.0)
        return np.sqrt(d.sum(axis=1) / np.maximum(valid.sum(axis=1), 1))

    def next_to(t: int, sign: int) -> int | None:
        lo, hi = round(DRIFT[0] * period), round(DRIFT[1] * period)
        # the period after the next start is compared while at least half of it lies in the stretch
        room = (last - t if sign > 0 else t) - (period // 2 if sign > 0 else 0)
        if room < lo:
            return None
        lags = np.arange(lo, min(hi, room) + 1)
        d = unlike(t, lags, sign)
        if d.min() > base:  # the period on is as unlike this one as unrelated poses: the bout has ended
            return None
        return snap(t + sign * int(lags[np.argmin(d)]))

    def snap(best: int) -> int:
        near = rows[np.abs(rows - best) <= SNAP * period]
        return int(near[np.argmin(np.abs(near - best))]) if near.size else best

    while (nxt := next_to(at[-1], 1)) is not None and nxt > at[-1]:
        at.append(nxt)
    while (before := next_to(at[0], -1)) is not None and before < at[0]:
        at.insert(0, before)
    # what is left at either end is a repetition running to the stretch's end when it lasts about a period, and
    # part of the repetition beside it when shorter
    if DRIFT[0] * period <= last - at[-1] <= DRIFT[1] * period:
        at.append(snap(last))
    elif 0 < last - at[-1] < DRIFT[0] * period and len(at) > 2:
        at[-1] = snap(last)
    if DRIFT[0] * period <= at[0] <= DRIFT[1] * period:
        at.insert(0, snap(0))
    elif 0 < at[0] < DRIFT[0] * period and len(at) > 2:
        at[0] = snap(0)
    return at
