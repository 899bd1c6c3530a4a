"""HCC+: the paper's hierarchy over the places where the body rests or slows down.

Paper-exact HCC cuts where neighbouring velocity clusters point more than 90
degrees apart.  On real labelled takes (bench/results.md) that misses what
people cut at: the body stopping and starting again, and slowing down
between two movements; and at rest, where the velocity is filtered noise
pointing anywhere, it cuts a hold into many pieces.  HCC+ keeps HCC's
clustering (smallest cosine distance first, least-squares slopes) but starts
it from primitives bounded by cues read off the reduced trajectory's speed:

- **rests**: runs slower than ``rest`` x the take's typical moving speed
  (its 90th percentile, so a take that rests half the time is read like one
  that never does), and always those slower than :data:`REST_FLOOR`
  (pauses shorter than ``gap`` seconds closed).  Each movement beside a rest
  ends and starts where its own speed falls to ``edge`` of its own peak (the
  motor-control convention for a movement's onset and offset), so a fast
  and a slow movement are each read by their own speed, and a small movement
  whose slow start and end fall under the take's rest threshold still ends
  where it slows to ``edge`` of its own peak.  When the body is between the
  two movements for ``pause`` seconds or more, the rest is a primitive of
  its own, cut at both ends and never inside, as people label a pause; a
  shorter rest is cut once, in the middle between the two.  A take's own
  resting start or end that long is cut where the motion starts or ends.
- **dips**: local minima of the speed outside rests that fall at least
  ``dip`` of the way from the lower neighbouring peak to zero: one movement
  handing over to the next without stopping.  A dip that falls ``stop`` of
  the way or more is a stop in all but name: the hierarchy never merges it.
  In a take that stops between its movements at least as often as it only
  slows (``stops_per_slowing``), the shallower dips are left out: there a
  slowing that does not come near a stop is a hand slowing within one
  movement.
- **the hierarchy**: HCC then merges neighbouring primitives from those
  starting clusters exactly as the paper does, while they turn by at most
  the merge angle.  A dip is removed when the movements on either side go
  the same way, which is a hand slowing within one reach.
- **turns** (:mod:`core.cycles`): a movement that goes round without resting
  or slowing (stirring) is cut once a turn, where it comes back to the pose
  it started from; these cuts are as strong as a deep dip.

Every cut has a strength on one scale, in degrees, and a granularity of g
keeps the cuts stronger than g (:func:`levels`): below 90, a dip's strength
is the angle above which the hierarchy keeps it (a slowing that turns less
merges first), and every dip is gone at 90, the deep ones too; from 90 to
180 the rests go, shortest first: a rest's strength is 90 + 90 x its length
over the take's longest rest, and the longest (180) is never removed.  So
the slider goes from every primitive at 0 to only the take's longest holds
at 180.

``REST``, ``PAUSE_S`` and the 30-degree default were chosen by the worse of
two labelled people together with the synthetic tuning seeds, and scored
leaving one person out (bench/tune_hccplus.py); ``EDGE``, ``DIP``, ``STOP``
and ``STOPS_PER_SLOWING`` are fixed by what they mean; what each cue adds is in
:mod:`core`'s docstring and the README's ablation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal

from . import cycles, hcc
from .baselines import runs, speed
from .settings import DEFAULT_MERGE_ANGLE, DEFAULT_PAUSE_S
from .settings import threshold as _threshold

#: a row rests below this share of the take's typical moving speed (its 90th percentile)
REST = 0.115
#: a movement ends and starts where its speed is this share of its own peak
EDGE = 0.1
#: a rest whose movements end and start this many seconds apart (or more) is a pause: cut at both ends.  A hold
#: of 0.3 s between two movements, plus their slow ends below ``EDGE``, lasts about this long; the default of
#: the ``pause`` setting (:data:`core.settings.DEFAULT_PAUSE_S`, where it was chosen)
PAUSE_S = DEFAULT_PAUSE_S
#: pauses in a rest shorter than this (seconds) are closed
GAP_S = 0.1
#: a dip counts when the speed falls this share of the way from the lower neighbouring peak to zero
DIP = 0.3
#: ... and is never merged when it falls this share of the way or more: a stop in all but name
STOP = 0.5
#: a take with at least this many rests between its movements per slowing that does not stop mostly stops:
#: its shallower dips are left out
STOPS_PER_SLOWING = 1.0
#: the percentile of the speed taken as the take's typical moving speed
MOVING_PERCENTILE = 90.0
#: the body rests below this speed (feature units per second) whatever the take's own speeds: sensor noise
#: in a take that mostly holds still is not motion.  Real takes rest at 0.13 or more (bench/still.py)
REST_FLOOR = 0.1


@dataclass(frozen=True)
class Cues:
    """Where HCC+ starts its hierarchy from, each sorted: rows cut at rests (with the length of each one's rest
    in rows), at stops (deep dips) and at dips (left to the hierarchy); and which rows rest."""

    rests: np.ndarray
    rest_rows: np.ndarray
    stops: np.ndarray
    dips: np.ndarray
    resting: np.ndarray

    @property
    def walls(self) -> np.ndarray:
        """The rows the hierarchy never merges."""
        return np.union1d(self.rests, self.stops)


def _close(mask: np.ndarray, gap: int) -> np.ndarray:
    """``mask`` with interior runs of False shorter than ``gap`` set True."""
    mask = mask.copy()
    for a, b in runs(~mask):
        if a > 0 and b < len(mask) - 1 and b - a + 1 < gap:
            mask[a : b + 1] = True
    return mask


def _ends(s: np.ndarray, a: int, b: int, before: int, after: int, edge: float) -> tuple[int, int]:
    """Where the movement before the rest ``a..b`` ends and the one after it starts, the movements spanning
    ``before..a-1`` and ``b+1..after-1``: where the speed last falls below ``edge`` x the earlier movement's
    peak on its way into the rest, and first rises above ``edge`` x the later one's on its way out (a dip
    inside a movement is not its end).  The rest's own ends where there is no movement or no such row."""
    end, start = a, b
    if before < a:
        low = edge * s[before:a].max()
        fast = np.flatnonzero(s[before:a] >= low)  # never empty: the peak is one
        end = before + int(fast[-1]) + 1
        if end == a:  # the movement is still faster than that where the rest begins: it ends inside
            slow = np.flatnonzero(s[a : b + 1] < low)
            end = a + int(slow[0]) if slow.size else a
    if b + 1 < after:
        low = edge * s[b + 1 : after].max()
        fast = np.flatnonzero(s[b + 1 : after] >= low)
        start = b + int(fast[0])
        if start == b:
            slow = np.flatnonzero(s[a : b + 1] < low)
            start = a + int(slow[-1]) if slow.size else b
    return end, start


def rests(s: np.ndarray, fps: float, *, rest: float = REST, edge: float = EDGE, gap: float = GAP_S
          ) -> tuple[np.ndarray, list[tuple[int, int, int, int]]]:  # fmt: skip
    """Which rows of the speed ``s`` (per row, :func:`core.baselines.speed`) rest, and every rest as
    ``(first row, last row, where the movement before it ends, where the one after it starts)``.  ``rest`` 0
    switches rests off, their floor with them."""
    n = len(s)
    moving = float(np.percentile(s, MOVING_PERCENTILE)) if n else 0.0
    if moving <= 0:
        return np.ones(n, dtype=bool), []
    resting_below = max(rest * moving, REST_FLOOR / fps) if rest > 0 else 0.0
    resting = _close(s < resting_below, max(1, round(gap * fps)))
    spans = runs(resting)
    out = []
    for i, (a, b) in enumerate(spans):
        before = spans[i - 1][1] + 1 if i else 0
        after = spans[i + 1][0] if i + 1 < len(spans) else n
        out.append((a, b, *_ends(s, a, b, before, after, edge)))
    return resting, out


def cues(
    Z: np.ndarray, fps: float, *, rest: float = REST, edge: float = EDGE, pause: float = PAUSE_S,
    gap: float = GAP_S, dip: float = DIP, stop: float = STOP, stops_per_slowing: float = STOPS_PER_SLOWING,
) -> Cues:  # fmt: skip
    """The rests, stops and dips of a reduced trajectory ``Z`` at ``fps`` (see the module's docstring)."""
    s = speed(Z)
    n = len(s)
    none = np.empty(0, dtype=np.int64)
    if float(np.percentile(s, MOVING_PERCENTILE)) <= 0:
        return Cues(none, none, none, none, np.ones(n, dtype=bool))
    short = max(1, round(gap * fps))
    resting, spans = rests(s, fps, rest=rest, edge=edge, gap=gap)
    cut: dict[int, int] = {}  # row -> the length of its rest
    brief = []
    stopped = 0  # rests between two movements
    for a, b, end, start in spans:
        long = start - end >= pause * fps
        length = b - a + 1
        if a == 0 or b == n - 1:  # the take's own resting start or end
            if long and length < n:
                cut[start if a == 0 else end] = length
        elif long:
            cut[end] = cut[start] = length
            stopped += 1
        elif length >= short:  # in the middle, between where one movement ends and the next starts
            cut[(end + start) // 2 if start >= end else (a + b) // 2] = length
            stopped += 1
        else:  # too brief to be a stop: a dip like any other
            brief.append(a + int(np.argmin(s[a : b + 1])))
    minima, props = signal.find_peaks(-s, prominence=0)
    prominence = props["prominences"]
    depth = prominence / np.maximum(s[minima] + prominence, np.finfo(float).tiny)
    outside = ~resting[minima]
    rows = np.array(sorted(r for r in cut if 0 < r < n - 1), dtype=np.int64)
    lengths = np.array([cut[r] for r in rows.tolist()], dtype=np.int64)
    stops = np.setdiff1d(minima[(depth >= stop) & outside], rows)
    slowings = minima[(depth >= dip) & (depth < stop) & outside]
    if stopped >= stops_per_slowing * (len(stops) + len(slowings)):
        # the take stops between its movements at least as often as it only slows: a slowing that does not
        # come near a stop is then within one movement (a hand slowing within one reach), not between two
        slowings = slowings[:0]
    dips = np.setdiff1d(np.union1d(slowings, brief), np.union1d(rows, stops))
    return Cues(rows, lengths, stops.astype(np.int64), dips.astype(np.int64), resting)


def rest_levels(lengths: np.ndarray) -> np.ndarray:
    """Levels of rests of these lengths: the strength 90 + 90 x length / the longest, as a cosine distance
    (1..2); ``inf`` for the longest, which no granularity removes."""
    if lengths.size == 0:
        return np.empty(0)
    share = lengths / lengths.max()
    out = np.array([_threshold(90.0 + 90.0 * x) for x in share.tolist()])
    out[share >= 1.0] = np.inf
    return out


def levels(Z: np.ndarray, fps: float, **constants: float) -> np.ndarray:
    """Every row's level (a cosine distance, as :func:`core.hcc.levels`; its strength in degrees is
    ``settings.angle(level)``): a row is a boundary at ``t`` iff its level is > ``t``.

    Dips: the distance at which the hierarchy merges them, at most 1 (90 degrees), which stops (deep dips)
    reach; rests: :func:`rest_levels`; where a movement that goes round without slowing starts each turn
    (:mod:`core.cycles`): 1, as a deep dip; 0 elsewhere.
    """
    found = cues(Z, fps, **constants)
    walls = found.walls
    cuts = np.union1d(walls, found.dips)
    level = np.zeros(len(Z))
    if cuts.size:
        level = np.minimum(hcc.levels(Z, start=[0, *cuts.tolist()], walls=walls), 1.0)
        level[found.rests] = rest_levels(found.rest_rows)
    level[cycles.cut(Z, fps, walls, found.dips, found.resting)] = 1.0
    return level


def boundaries(Z: np.ndarray, fps: float, threshold: float | None = None, **constants: float) -> np.ndarray:
    """HCC+ boundaries of a reduced trajectory ``Z`` (frames x k) at ``fps``, keeping the cuts whose level is
    above ``threshold`` (a cosine distance; None: HCC+'s default granularity)."""
    if threshold is None:
        threshold = _threshold(DEFAULT_MERGE_ANGLE["hcc+"])
    return np.flatnonzero(levels(Z, fps, **constants) > threshold)
