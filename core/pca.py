"""Principal components up to a share of variance (step 3 of the paper), and for HCC+ those a fast rhythm moves in."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: each rhythm that raises the cutoff (:func:`core.tempo.rhythms`) also keeps ``variance`` of its own velocity in
#: the components, adding those that carry at least this share of it each: the fewest that reach the take's
#: variance are where the body goes, and a quick small stroke moves little but fast.  On the worst repeated-work
#: regime (fast, bench/repetitions.py) over the tuning seeds and twelve more (106-117), 0.25 and 0.3 tie (0.918,
#: 0.917); 0.35 leads the six tuning seeds (0.921 against 0.911) and trails on the twelve (0.900 against 0.922);
#: 0.15 scores 0.892; lower shares add components that hold a fast bout's noise and fill the dips between loops
FAST_SHARE = 0.25
#: the take's detail (what kinds across takes are read in) keeps the fewest components reaching this share:
#: what tells two movements apart may lie in components this take's own variance share drops, as other takes
#: move there.  On pick-and-place, every share from 0.9 up gives both people their best (subject 2 0.757 -> 0.967
#: over the six movements, subject 1 0.895 at every share; bench/repetitions.py, ``detail_table``)
DETAIL_VARIANCE = 0.95


@dataclass(frozen=True)
class Reduction:
    """The reduced trajectory and what it kept."""

    Z: np.ndarray
    components: int
    explained: float
    #: the centred rows on the components reaching :data:`DETAIL_VARIANCE` and those of ``Z`` (``Z`` is some of
    #: its columns)
    detail: np.ndarray | None = None
    #: the detail's components (components x dims): the detail is the centred rows times its transpose
    detail_axes: np.ndarray | None = None
    #: ``Z``'s components (components x dims): ``Z`` is the centred rows times its transpose
    axes: np.ndarray | None = None


def reduce(X: np.ndarray, variance: float = 0.8, fast: np.ndarray | None = None) -> Reduction:
    """Project centred rows onto the fewest components explaining >= ``variance``, and, for each rhythm
    ``fast`` marks (per row, its number from 1; 0: none), onto those that carry what moves in it too
    (:data:`FAST_SHARE`); and onto those reaching :data:`DETAIL_VARIANCE` (the detail).

    The components come from the SVD of the centred scatter matrix
    (dims x dims), which gives the same components and variances as the SVD
    of the centred rows at a fraction of the cost for tall takes.  Constant
    input has no variance to explain; it keeps one (zero) component so later
    stages see a flat line.
    """
    if not 0 < variance <= 1:
        raise ValueError(f"variance share must lie in (0, 1], got {variance}")
    centred = X - X.mean(axis=0)
    _, power, Vt = np.linalg.svd(centred.T @ centred, hermitian=True)
    total = power.sum()
    if total <= 1e-300:
        flat, none = np.zeros((X.shape[0], 1)), np.zeros((1, X.shape[1]))
        return Reduction(flat, 1, 1.0, flat, none, none)
    k, _ = kept(power, variance)
    chosen = list(range(k))
    if fast is not None:
        step = np.diff(X, axis=0)
        # each rhythm on its own: pooled, fast bouts that move in different components would each carry too
        # little of the whole to earn one
        for r in np.unique(fast[fast > 0]).tolist():
            d = step[fast[1:] == r]
            if len(d) == 0:
                continue
            energy = np.einsum("ij,jk,ik->i", Vt, d.T @ d, Vt)  # each component's share of the rhythm's velocity
            for j in np.argsort(-energy, kind="stable").tolist():
                if energy[chosen].sum() >= variance * energy.sum() or energy[j] < FAST_SHARE * energy.sum():
                    break
                if j not in chosen:
                    chosen.append(j)
        chosen.sort()
    detailed = sorted(set(range(kept(power, DETAIL_VARIANCE)[0])) | set(chosen))
    # one product for both, as components x frames (BLAS's fastest layout for it)
    detail = (Vt[detailed] @ centred.T).T
    Z = np.ascontiguousarray(detail[:, [detailed.index(j) for j in chosen]])  # rows contiguous for HCC
    share = float(power[chosen].sum() / total)
    return Reduction(Z, len(chosen), share, detail, Vt[detailed], Vt[chosen])


def kept(power: np.ndarray, variance: float) -> tuple[int, float]:
    """How many of the components with these variances (largest first) reach ``variance``, and the share
    they explain."""
    share = np.cumsum(power) / max(float(power.sum()), 1e-300)
    # the tolerance keeps exact shares (e.g. 0.8 of two equal components) from
    # being missed through rounding
    k = min(int(np.searchsorted(share, variance - 1e-12) + 1), len(power))
    return k, float(share[k - 1])
