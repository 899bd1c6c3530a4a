"""A take's tempo, and the low-pass cutoff that keeps it: a cutoff must not remove the motion's own rhythm."""

from __future__ import annotations

import numpy as np

from .settings import Settings

#: HCC+ filters a take at no less than this many times its tempo (the peak of its power spectrum above
#: :data:`TEMPO_FLOOR_HZ`): a cutoff must not remove the motion's own rhythm, such as beating eggs at four
#: beats a second.  Real takes and the benches' peak at 0.2-0.7 Hz (bench/repetitions.py), where the
#: default 3 Hz holds
TEMPO_FACTOR = 1.5
TEMPO_FLOOR_HZ = 0.2
#: ... and a rhythm's band (within a tenth of its frequency) is this many times the spectrum's median power:
#: noise, whose spectrum is flat, has no tempo
TEMPO_PROMINENCE = 10.0


def tempo(X: np.ndarray, fps: float) -> float:
    """The take's tempo: the frequency (Hz) of the peak of its columns' summed power spectrum above
    :data:`TEMPO_FLOOR_HZ` (a Hann window against the edges), when it stands out of the spectrum
    (:data:`TEMPO_PROMINENCE`: a rhythm, not noise's flat spectrum); else 0."""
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


def cutoff_for(X: np.ndarray, fps: float, settings: Settings) -> float:
    """The cutoff a take is filtered at: the setting's, raised for HCC+ to :data:`TEMPO_FACTOR` x the take's
    tempo when that is higher (below 0.45 x the frame rate); the paper's methods keep the setting's."""
    if settings.method != "hcc+":
        return settings.cutoff_hz
    return max(settings.cutoff_hz, min(TEMPO_FACTOR * tempo(X, fps), 0.45 * fps))
