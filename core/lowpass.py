"""Zero-phase Butterworth low-pass (step 2 of the paper).

The paper's "0.1 Hz" is Matlab's normalised cutoff, 0.1 x Nyquist, which is
3 Hz at 60 fps; here the cutoff is given in Hz and normalised by the real fps.
Filtering forwards and backwards doubles the order and cancels the phase
shift, so boundaries are not delayed.
"""

from __future__ import annotations

import numpy as np
from scipy import signal


def design(fps: float, cutoff_hz: float, order: int) -> np.ndarray:
    """Second-order sections of the Butterworth low-pass for ``fps``."""
    if order < 1:
        raise ValueError(f"filter order must be at least 1, got {order}")
    nyquist = fps / 2.0
    if not 0 < cutoff_hz < nyquist:
        raise ValueError(f"cutoff {cutoff_hz} Hz must lie between 0 and the Nyquist frequency {nyquist:g} Hz (fps / 2)")
    return signal.butter(int(order), cutoff_hz / nyquist, output="sos")


def lowpass(X: np.ndarray, fps: float, cutoff_hz: float, order: int) -> np.ndarray:
    """Filter every column of ``X`` (frames x dims) forwards and backwards with ``sosfiltfilt``.

    Takes shorter than scipy's default edge padding are padded as far as they
    allow (``frames - 1``) instead of failing.
    """
    sos = design(fps, cutoff_hz, order)
    default_pad = 3 * (2 * len(sos) + 1 - min((sos[:, 2] == 0).sum(), (sos[:, 5] == 0).sum()))
    return signal.sosfiltfilt(sos, X, axis=0, padlen=min(default_pad, len(X) - 1))
