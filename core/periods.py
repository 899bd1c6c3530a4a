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

#: the rate poses are compared at (Hz): a stroke of 0.1 s is read at three moments.  At 10 Hz the generator's fastest
#: strokes (0.15-0.3 s) were read at a multiple of their period (its fast regime 0.903 phase-free, 0.920 at 30 Hz);
#: the exercises' share of frames in bouts is the same at both (bench/repetitions.py, bench/periods.py)
RATE_HZ = 30.0
#: a stretch is a bout when it comes back within this share of the unrelated distance (1); and a movement has sides
#: when its poses lie further than this from their own mirrors (its mirror would not count as a return of it).
#: On ``cmu_exercises`` every labelled bout comes back within 0.78 but a jog at 0.85 and 1.8 s of a twist at 1.25;
#: the share of their frames inside bouts is at its most from 0.8 (0.921, the same to 1.0; 0.850 at 0.7), where the
#: out-of-sample pick-and-place recordings, one task each, have 0.247 of theirs inside bouts (0.29 at 0.85 and 0.9,
#: 0.33 at 1.0) and the bundled walks and jumps score the same from 0.6 to 0.9.  The
#: twists, toe touches and knee raises lie 0.99-1.61 from their mirrors, the jumping jacks, squats, arm circles and
#: jogs 0.12-0.62 (bench/periods.py)
RETURN = 0.8
#: the longest period read (seconds): two of them already fill most of the longest activity (30 s)
MAX_PERIOD_S = 12.0
#: a repetition lasts between these shares of the bout's period.  0.5-1.5 raised the exercises' frames in bouts
#: (0.872 against 0.847, before a bout spanned its activity) and lowered the generator's fast, loops and swaying
#: regimes by 0.002-0.004; 0.7-1.3 lowered the exercises to 0.786
DRIFT = (0.6, 1.4)
#: a repetition starts at a primitive boundary within this share of a period of where its way comes nearest: 0 (never)
#: gave the exercises 0.852 against 0.847 (before a bout spanned its activity), the other generator's uneven sizes
#: 0.970 against 0.982 phase-free and its fast variant 0.957 against 0.954; 0.25 lowered the exercises to 0.824
SNAP = 0.15


@dataclass(frozen=True)
class Period:
    """A stretch's period (rows), how near it comes back (``unlike``, 0-1), and whether each repetition is
    the mirror of the one before (one side, then the other)."""

    rows: float
    unlike: float
    mirrored: bool


def unrelated(Y: np.ndarray) -> float:
    """How far apart two unrelated poses of ``Y`` lie: the root-mean-square distance between two of its rows
    drawn at random, the square root of twice their mean squared distance from the mean pose."""
    return float(np.sqrt(2 * np.mean(np.sum((Y - Y.mean(axis=0)) ** 2, axis=1))))


def _unlike(A: np.ndarray, B: np.ndarray, most: int) -> np.ndarray:
    """``unlike`` at lags 1..``most`` (samples; 0: at lag 0 alone): poses ``A`` against ``B`` (``A`` or its
    mirror) a lag later.  Every lag at once: the mean square distance over the rows a lag apart is their
    squares' sums less twice their cross-correlation (one FFT each), not a pass over the rows per lag."""
    base = unrelated(A)
    mean = A.mean(axis=0)
    A, B = A - mean, B - mean  # distances do not move; the sums of squares stay small
    if base <= 0:
        return np.ones(max(most, 1))
    if most == 0:
        return np.array([np.sqrt(np.mean(np.sum((B - A) ** 2, axis=1))) / base])
    n = len(A)
    size = 1 << int(2 * n - 1).bit_length()
    cross = np.fft.irfft((np.fft.rfft(B, size, axis=0) * np.fft.rfft(A, size, axis=0).conj()).sum(axis=1), size)
    lags = np.arange(1, most + 1)
    a2, b2 = np.cumsum(np.sum(A**2, axis=1)), np.cumsum(np.sum(B**2, axis=1))
    pairs = n - lags  # rows A[i] and B[i + lag] for i < n - lag
    square = a2[pairs - 1] + (b2[-1] - b2[lags - 1]) - 2 * cross[lags]
    return np.sqrt(np.maximum(square, 0.0) / pairs) / base


def _past_first_peak(d: np.ndarray) -> int:
    """The index from which returns count: the first local maximum of ``d`` (the body has gone furthest)."""
    rising = np.flatnonzero((d[1:-1] >= d[:-2]) & (d[1:-1] >= d[2:]))
    return int(rising[0]) + 1 if rising.size else len(d)


def nearest_return(Y: np.ndarray, fps: float, mirrored: np.ndarray | None = None) -> Period | None:
    """How near the stretch ``Y`` (rows at ``fps``; ``mirrored``: the same rows mirrored) comes back, and at
    what lag, however far that is (None: too short to go away and come back)."""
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
    return None if best is None else Period(float((best[1] + 1) * step), best[0], best[2])


def period(Y: np.ndarray, fps: float, mirrored: np.ndarray | None = None) -> Period | None:
    """The period of the stretch ``Y`` (rows at ``fps``; ``mirrored``: the same rows mirrored), or None when
    it does not come back within :data:`RETURN` or holds fewer than two periods."""
    found = nearest_return(Y, fps, mirrored)
    if found is None or found.unlike > RETURN or 2 * found.rows > len(Y):
        return None
    return found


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
    base = unrelated(Y[::step])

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
        top = min(hi, room)
        coarse = np.arange(lo, top + 1, step)  # every moment, then every row about the nearest
        d = unlike(t, coarse, sign)
        if d.min() > base:  # the period on is as unlike this one as unrelated poses: the bout has ended
            return None
        near = int(coarse[np.argmin(d)])
        fine = np.arange(max(lo, near - step + 1), min(top, near + step - 1) + 1)
        return snap(t + sign * int(fine[np.argmin(unlike(t, fine, sign))]))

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
