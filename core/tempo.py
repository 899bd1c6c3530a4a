"""A take's tempo, and the low-pass cutoff that keeps it: a cutoff must not remove the motion's own rhythm.

HCC+ reads the tempo in windows of :data:`WINDOW_S`, half overlapping, so a
fast bout in an otherwise slow take (beating eggs between two reaches) keeps
its beats: each row is filtered at the highest cutoff of the windows it lies
in (a rhythm's first beats share a window with the slow movement before
them), and where the cutoff changes the two are cross-faded over
:data:`RAMP_S`.  A take whose every window keeps the setting's cutoff is
filtered once, exactly as the paper filters it.  Such a rhythm also keeps
its own components in the PCA (:data:`core.pca.FAST_SHARE`).
"""

from __future__ import annotations

import numpy as np
from scipy.ndimage import uniform_filter1d

from .lowpass import lowpass
from .settings import Settings

#: HCC+ filters a window at no less than this many times its tempo (the peak of its power spectrum above
#: :data:`TEMPO_FLOOR_HZ`): a cutoff must not remove the motion's own rhythm, such as beating eggs at four
#: beats a second.  Real takes and the benches' everyday movements peak below 2 Hz, where the default
#: 3 Hz holds
TEMPO_FACTOR = 1.5
TEMPO_FLOOR_HZ = 0.2
#: ... and a rhythm's band (within a tenth of its frequency) is this many times the spectrum's median power:
#: noise, whose spectrum is flat, has no tempo
TEMPO_PROMINENCE = 10.0
#: the tempo is read in windows this long (seconds), half overlapping; 2 s leads by 0.001 on the worst repeated-work
#: regime of the tuning seeds (fast) and lowered the other generator's uneven tempo from 0.909 to 0.893 strict at
#: 1/3 s (bench/periodic.py): no clear lead, so 4 s stays (``window_table``)
WINDOW_S = 4.0
#: where a row's cutoff changes, the two are cross-faded over this long (seconds); 2 s leads the worst repeated-work
#: regime of the tuning seeds by 0.007 (fast) and trails on seeds 106-117 (fast 0.921 against 0.922, loops 0.942
#: against 0.944), so 1 s stays (bench/repetitions.py)
RAMP_S = 1.0
#: a window's cutoff is rounded down to a multiple of this (Hz), so a take is filtered at a few cutoffs
STEP_HZ = 0.5


def tempo(X: np.ndarray, fps: float) -> float:
    """The tempo of ``X`` (a take or a window of it): the frequency (Hz) of the peak of its columns' summed
    power spectrum above :data:`TEMPO_FLOOR_HZ` (a Hann window against the edges), when it stands out of the
    spectrum (:data:`TEMPO_PROMINENCE`: a rhythm, not noise's flat spectrum); else 0."""
    if len(X) < 8:
        return 0.0
    Y = (X - X.mean(axis=0)) * np.hanning(len(X))[:, None]
    power = (np.abs(np.fft.rfft(Y, axis=0)) ** 2).sum(axis=1)
    f = np.fft.rfftfreq(len(X), 1.0 / fps)
    above = f > TEMPO_FLOOR_HZ
    if not above.any() or power[above].sum() <= 0:
        return 0.0
    peak = float(f[above][np.argmax(power[above])])
    band = above & (np.abs(f - peak) <= 0.1 * peak)
    return peak if power[band].mean() >= TEMPO_PROMINENCE * float(np.median(power[above])) else 0.0


def windows(frames: int, fps: float) -> list[tuple[int, int]]:
    """Rows [a, b) of the windows the tempo is read in: :data:`WINDOW_S` long, half overlapping, the last one
    ending at the take's end; a take no longer than one window is one."""
    w = round(WINDOW_S * fps)
    if frames <= w:
        return [(0, frames)]
    starts = list(range(0, frames - w + 1, max(1, w // 2)))
    if starts[-1] + w < frames:
        starts.append(frames - w)
    return [(a, a + w) for a in starts]


def cutoffs(X: np.ndarray, fps: float, settings: Settings) -> list[tuple[int, int, float]]:
    """Each window of :func:`windows` with the cutoff it is filtered at: the setting's, raised for HCC+ to
    :data:`TEMPO_FACTOR` x the window's tempo when that is higher (rounded down to :data:`STEP_HZ`, below
    0.45 x the frame rate); the paper's methods keep the setting's everywhere."""
    base = settings.cutoff_hz
    if settings.method != "hcc+":
        return [(0, len(X), base)]
    out = []
    for a, b in windows(len(X), fps):
        c = min(TEMPO_FACTOR * tempo(X[a:b], fps), 0.45 * fps)
        out.append((a, b, max(base, np.floor(c / STEP_HZ) * STEP_HZ) if c > base else base))
    return out


def per_row(X: np.ndarray, fps: float, settings: Settings) -> np.ndarray:
    """Each row's cutoff: the highest of the windows it lies in (:func:`cutoffs`), as a rhythm's first beats
    share a window with the slow movement before them."""
    out = np.zeros(len(X))
    for a, b, c in cutoffs(X, fps, settings):
        out[a:b] = np.maximum(out[a:b], c)
    return out


def rhythms(rows: np.ndarray, base: float) -> np.ndarray:
    """Per row, which rhythm raises its cutoff above ``base`` (numbered from 1; 0: none): each run of rows
    filtered at one raised cutoff."""
    raised = rows > base
    change = np.flatnonzero(np.diff(rows) != 0) + 1
    run = np.zeros(len(rows), dtype=np.int64)
    run[change] = 1
    return np.where(raised, np.cumsum(run) + 1, 0)


def filtered(X: np.ndarray, fps: float, settings: Settings,
             rows: np.ndarray | None = None) -> tuple[np.ndarray, float]:  # fmt: skip
    """``X`` low-passed (zero-phase), each row at its own cutoff (``rows``, default :func:`per_row`),
    cross-faded over :data:`RAMP_S` where that changes; and the highest cutoff used."""
    rows = per_row(X, fps, settings) if rows is None else rows
    used = np.unique(rows).tolist()
    if len(used) == 1:
        return lowpass(X, fps, used[0], settings.filter_order), used[0]
    ramp = max(1, round(RAMP_S * fps))
    total = np.zeros_like(X, dtype=float)
    for c in used:
        w = uniform_filter1d((rows == c).astype(float), ramp, mode="nearest")
        total += w[:, None] * lowpass(X, fps, c, settings.filter_order)
    return total, used[-1]
