"""Zero-phase Butterworth low-pass (step 2 of the paper).

The paper's "0.1 Hz" is Matlab's normalised cutoff, 0.1 x Nyquist, which is
3 Hz at 60 fps; here the cutoff is given in Hz and normalised by the real fps.
Filtering forwards and backwards doubles the order and cancels the phase
shift, so boundaries are not delayed.
"""

from __future__ import annotations

import functools
import itertools
import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from scipy import signal

#: takes with at least this many samples (frames x channels) are filtered in channel blocks on several threads
THREADED_SAMPLES = 200_000


def design(fps: float, cutoff_hz: float = 3.0, order: int = 5) -> np.ndarray:
    """Second-order sections of the Butterworth low-pass for ``fps``."""
    if order < 1:
        raise ValueError(f"filter order must be at least 1, got {order}")
    nyquist = fps / 2.0
    if not 0 < cutoff_hz < nyquist:
        raise ValueError(f"cutoff {cutoff_hz} Hz must lie between 0 and the Nyquist frequency {nyquist:g} Hz (fps / 2)")
    return signal.butter(int(order), cutoff_hz / nyquist, output="sos")


def lowpass(X: np.ndarray, fps: float, cutoff_hz: float = 3.0, order: int = 5) -> np.ndarray:
    """Filter every column of ``X`` (frames x dims) with no phase shift.

    The result is ``scipy.signal.sosfiltfilt(sos, X, axis=0, padlen=...)``
    exactly (a test checks it bit for bit): the same odd extension at both
    ends and the same steady-state start of each pass, but with each channel
    contiguous in time, the start state solved once per design, and long
    takes filtered in channel blocks on several threads (scipy's ``sosfilt``
    releases the GIL).  Sequences shorter than scipy's default edge padding
    are padded as far as they allow (``padlen = frames - 1``) instead of failing.
    """
    sos = design(fps, cutoff_hz, order)
    default_pad = 3 * (2 * len(sos) + 1 - min((sos[:, 2] == 0).sum(), (sos[:, 5] == 0).sum()))
    pad = min(default_pad, X.shape[0] - 1)
    channels = np.ascontiguousarray(np.asarray(X, dtype=np.float64).T)
    zi = _start_state(sos.tobytes(), sos.shape)
    out = np.empty_like(channels)
    blocks = min(_workers(), channels.shape[0]) if channels.size >= THREADED_SAMPLES else 1
    edges = [round(i * channels.shape[0] / blocks) for i in range(blocks + 1)]
    first, *rest = (slice(a, b) for a, b in itertools.pairwise(edges))
    others = [_pool().submit(_filtfilt, sos, zi, pad, channels, out, rows) for rows in rest]
    _filtfilt(sos, zi, pad, channels, out, first)  # this thread filters a block too instead of waiting
    for f in others:
        f.result()
    return out.T


def _filtfilt(sos: np.ndarray, zi: np.ndarray, pad: int, channels: np.ndarray, out: np.ndarray, rows: slice) -> None:
    """``sosfiltfilt`` along time of ``channels[rows]`` (channels x frames) into ``out[rows]``, step for step."""
    x = channels[rows]
    n = x.shape[1]
    ext = np.empty((x.shape[0], n + 2 * pad))
    ext[:, pad : pad + n] = x
    ext[:, :pad] = 2 * x[:, :1] - x[:, pad:0:-1]  # odd extension: reflected through the end values
    ext[:, pad + n :] = 2 * x[:, -1:] - x[:, -2 : -pad - 2 : -1]
    y, _ = signal.sosfilt(sos, ext, axis=-1, zi=zi[:, None, :] * ext[None, :, :1])
    y = y[:, ::-1]
    y, _ = signal.sosfilt(sos, y, axis=-1, zi=zi[:, None, :] * y[None, :, :1])
    out[rows] = y[:, ::-1][:, pad : pad + n]


@functools.lru_cache(maxsize=16)
def _start_state(sos_bytes: bytes, shape: tuple[int, int]) -> np.ndarray:
    """``sosfilt_zi`` of a design: the state of a filter that has long seen a constant 1."""
    return signal.sosfilt_zi(np.frombuffer(sos_bytes).reshape(shape))


def _workers() -> int:
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        cores = os.cpu_count() or 1
    return max(1, min(cores, 4))


@functools.lru_cache(maxsize=1)
def _pool() -> ThreadPoolExecutor:
    return ThreadPoolExecutor(max_workers=max(1, _workers() - 1), thread_name_prefix="mocapseg-lowpass")
