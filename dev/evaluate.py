"""Precision, recall and F1 of boundaries against a reference (step 6 of the paper)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Match:
    """How well ``predicted`` boundaries match ``reference`` ones."""

    precision: float
    recall: float
    f1: float
    matched: int
    predicted: int
    reference: int


def match(predicted: np.ndarray, reference: np.ndarray, tolerance: float) -> Match:
    """One-to-one matching within ``tolerance`` (same unit as the boundaries).

    Each reference boundary matches at most one prediction and vice versa.
    On a line, sweeping both sorted lists and pairing the first two within
    reach gives the largest possible number of pairs.  With nothing predicted
    and nothing to find, the score is perfect.
    """
    p = np.sort(np.asarray(predicted, dtype=np.float64).ravel())
    r = np.sort(np.asarray(reference, dtype=np.float64).ravel())
    i = j = tp = 0
    while i < len(p) and j < len(r):
        if abs(p[i] - r[j]) <= tolerance:
            tp += 1
            i += 1
            j += 1
        elif p[i] < r[j]:
            i += 1
        else:
            j += 1
    precision = tp / len(p) if len(p) else float(len(r) == 0)
    recall = tp / len(r) if len(r) else float(len(p) == 0)
    f1 = 2 * precision * recall / (precision + recall) if precision + recall else 0.0
    return Match(precision, recall, f1, tp, len(p), len(r))


def frames_tolerance(fps: float, frames_at_60: float = 10.0) -> float:
    """The paper's tolerance, 10 frames at 60 fps, in frames at ``fps``."""
    return frames_at_60 * fps / 60.0
