"""HCC+: the paper's hierarchy over the places where the body rests or slows down.

Paper-exact HCC cuts where neighbouring velocity clusters point more than 90
degrees apart.  On real labelled takes (bench/results.md) that misses what
people cut at: the body stopping and starting again, and slowing down
between two movements; and at rest, where the velocity is filtered noise
pointing anywhere, it cuts a hold into many pieces.  HCC+ keeps HCC's
clustering (smallest cosine distance first, least-squares slopes) but starts
it from primitives bounded by three cues read off the reduced trajectory's
speed, measured against the take's typical moving speed (its 90th
percentile, so a take that rests half the time is read like one that never
does):

- **rests**: runs slower than ``rest`` x that speed, and always those slower
  than :data:`REST_FLOOR` (pauses shorter than ``gap`` seconds closed).  A
  long rest is a primitive of its own, cut where the body stops and where
  it starts again, never inside; a shorter one is
  cut once, in its middle.  A rest is long when it lasts ``hold`` seconds,
  or when the body is still for ``still`` seconds of it: the run below the
  threshold also holds the slow end and start of the movements beside it,
  a share of each movement's length, which :func:`_borrowed` takes off (for a
  bell-shaped, minimum-jerk speed profile, from the movement's width at half
  its peak).  A take's own resting start or end is cut where the motion
  starts or ends, when it is that long.  Beside a small movement (peaking
  below ``small`` of the typical speed), whose slow start and end fall under
  the take's threshold, a rest is measured against that movement's own
  peak instead.
- **dips**: local minima of the speed outside rests that fall at least
  ``dip`` of the way from the lower neighbouring peak to zero: one movement
  handing over to the next without stopping.
- **the hierarchy**: HCC then merges neighbouring primitives from those
  starting clusters exactly as the paper does, while they turn by at most
  the merge angle.  Rests are never merged (the body stopped: whatever the
  directions, a primitive ended there); a dip is removed when the movements
  on either side go the same way, which is a hand slowing within one reach.

Each boundary's strength is the merge angle above which it disappears
(180 for rests).  What each cue adds is in :mod:`core`'s docstring and the
README's ablation.  The constants and the 45-degree default were chosen on
the real labels together with the synthetic tuning seeds, and scored by
nested leave-one-recording-out cross-validation (bench/tune_hccplus.py).
"""

from __future__ import annotations

import numpy as np
from scipy import signal

from . import hcc
from .baselines import runs, speed

#: a row rests below this share of the take's typical moving speed (its 90th percentile)
REST = 0.145
#: a rest this long (seconds) or longer is a primitive of its own: cut at both ends
HOLD_S = 0.65
#: ... and so is a rest whose body is still this long, the slow end and start of the movements beside it
#: taken off: a hold between short movements borrows little of them
STILL_S = 0.4
#: pauses in a rest shorter than this (seconds) are closed
GAP_S = 0.1
#: a dip counts when the speed falls this share of the way from the lower neighbouring peak to zero
DIP = 0.3
#: the percentile of the speed taken as the take's typical moving speed
MOVING_PERCENTILE = 90.0
#: a movement peaking below this share of the typical moving speed is small: the rests beside it are
#: measured against its own peak
SMALL = 0.5
#: the body rests below this speed (feature units per second) whatever the take's own speeds: sensor noise
#: in a take that mostly holds still is not motion.  Real takes rest at 0.23 or more (bench/still.py)
REST_FLOOR = 0.1


def _close(mask: np.ndarray, gap: int) -> np.ndarray:
    """``mask`` with interior runs of False shorter than ``gap`` set True."""
    mask = mask.copy()
    for a, b in runs(~mask):
        if a > 0 and b < len(mask) - 1 and b - a + 1 < gap:
            mask[a : b + 1] = True
    return mask


def _local(s: np.ndarray, spans: list[tuple[int, int]], i: int, rest: float, gap: int,
           small: float) -> tuple[int, int, float] | None:  # fmt: skip
    """Rest ``i`` of ``spans`` measured against the movements on either side of it when one is small.

    A movement peaking below ``small`` (``SMALL`` x the typical speed) spends its slow start
    and end under the take's rest threshold, which would stretch the rests
    beside it: such a rest is the run around its slowest row slower than
    ``rest`` x the slower neighbouring movement's peak (pauses under ``gap``
    rows closed).  Returns that run and its threshold, or None when neither movement is small.
    """
    a, b = spans[i]
    peaks = []
    if a > 0:
        peaks.append(s[(spans[i - 1][1] + 1 if i else 0) : a].max())
    if b < len(s) - 1:
        peaks.append(s[b + 1 : (spans[i + 1][0] if i + 1 < len(spans) else len(s))].max())
    if not peaks or min(peaks) >= small:
        return None
    threshold = rest * min(peaks)
    still = _close(s[a : b + 1] < threshold, gap)
    low = int(np.argmin(s[a : b + 1]))
    p, q = next(((a + p, a + q) for p, q in runs(still) if p <= low <= q), (a + low, a + low))
    return p, q, threshold


def _slow_share(ratio: float) -> float:
    """How much of a bell-shaped (minimum-jerk) movement is slower than ``ratio`` x its peak, at each end,
    per its width at half the peak: what a rest measured by a threshold borrows from each movement beside it."""
    if not 0 < ratio < 1:
        return 0.0
    start = (1 - np.sqrt(1 - np.sqrt(ratio))) / 2  # 30 t^2 (1 - t)^2 / 1.875 = ratio
    return float(start / np.sqrt(1 - np.sqrt(0.5)))  # the half-peak width is sqrt(1 - sqrt(1/2)) of the movement


def _borrowed(s: np.ndarray, a: int, b: int, threshold: float, peaks: np.ndarray, widths: np.ndarray) -> float:
    """Rows of the rest ``a..b`` that are the slow end of the movement before it and the slow start of the one
    after (``peaks`` of the speed, ``widths`` at half of each), when there is one."""
    before, after = np.searchsorted(peaks, a), np.searchsorted(peaks, b, "right")
    left = _slow_share(threshold / s[peaks[before - 1]]) * widths[before - 1] if before > 0 and a > 0 else 0.0
    right = _slow_share(threshold / s[peaks[after]]) * widths[after] if after < len(peaks) and b < len(s) - 1 else 0.0
    return left + right


def cues(
    Z: np.ndarray, fps: float, *, rest: float = REST, hold: float = HOLD_S, gap: float = GAP_S, dip: float = DIP,
    small: float = SMALL, still: float = STILL_S,
) -> tuple[np.ndarray, np.ndarray]:
    """Rows cut at rests (never merged) and at dips (left to the hierarchy), each sorted."""
    s = speed(Z)
    n = len(s)
    moving = float(np.percentile(s, MOVING_PERCENTILE))
    if moving <= 0:
        return np.empty(0, dtype=np.int64), np.empty(0, dtype=np.int64)
    long_rest, short = hold * fps, max(1, round(gap * fps))
    # the speed is per row; ``rest`` 0 switches rests off, their floor with them
    resting_below = max(rest * moving, REST_FLOOR / fps) if rest > 0 else 0.0
    resting = _close(s < resting_below, short)
    peaks, _ = signal.find_peaks(s, prominence=resting_below)
    widths = signal.peak_widths(s, peaks, rel_height=0.5)[0]
    at_rest, brief = [], []
    spans = runs(resting)
    for i, (a, b) in enumerate(spans):
        threshold = resting_below
        if 0 < a and b < n - 1:  # measured against a small movement beside it
            local = _local(s, spans, i, rest, short, small * moving)
            if local is not None and local[1] - local[0] + 1 >= short:
                a, b, threshold = local
        length = b - a + 1
        long = length >= long_rest or length - _borrowed(s, a, b, threshold, peaks, widths) >= still * fps
        if a == 0 or b == n - 1:  # the take's own resting start or end
            if long and length < n:
                at_rest.append(b if a == 0 else a)
        elif long:
            at_rest += [a, b]
        elif length >= short:
            at_rest.append((a + b) // 2)
        else:  # too brief to be a stop: a dip like any other
            brief.append(a + int(np.argmin(s[a : b + 1])))
    minima, props = signal.find_peaks(-s, prominence=0)
    prominence = props["prominences"]
    depth = prominence / np.maximum(s[minima] + prominence, np.finfo(float).tiny)
    dips = np.union1d(minima[(depth >= dip) & ~resting[minima]], brief)
    rested = np.unique(np.array(at_rest, dtype=np.int64))
    rested = rested[(rested > 0) & (rested < n - 1)]
    return rested, np.setdiff1d(dips, rested).astype(np.int64)


def levels(Z: np.ndarray, fps: float, **constants: float) -> np.ndarray:
    """Every row's level (cosine distance, as :func:`core.hcc.levels`): ``inf`` at rests, the distance at
    which the hierarchy merges it at dips, 0 elsewhere.  A row is a boundary at ``t`` iff its level is > ``t``."""
    rested, dips = cues(Z, fps, **constants)
    n = len(Z)
    cuts = np.union1d(rested, dips)
    if cuts.size == 0:
        return np.zeros(n)
    return hcc.levels(Z, start=[0, *cuts.tolist()], walls=rested)


def boundaries(Z: np.ndarray, fps: float, threshold: float = 1.0, **constants: float) -> np.ndarray:
    """HCC+ boundaries of a reduced trajectory ``Z`` (frames x k) at ``fps``, merging up to ``threshold``."""
    return np.flatnonzero(levels(Z, fps, **constants) > threshold)
