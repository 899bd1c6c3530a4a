"""mocapseg core: low-level segmentation of motion-capture data.

A numpy/scipy engine with no Blender dependency, one module per stage of
Yang et al., "Low Level Segmentation of Motion Capture Data based on
Hierarchical Clustering with Cosine Distance":

- :mod:`.features`  joint rotations -> continuous feature rows
- :mod:`.lowpass`   zero-phase Butterworth low-pass
- :mod:`.pca`       principal components up to a variance share
- :mod:`.cosine`    velocities and cosine distance
- :mod:`.hcc`       hierarchical cosine clustering (the method), with every row's level in the hierarchy
- :mod:`.hccplus`   HCC+, the paper's hierarchy over where the body rests or slows (the default)
- :mod:`.baselines` the paper's velocity and curvature baselines
- :mod:`.settings`  every parameter, its default and range, once
- :mod:`.pipeline`  the whole pipeline, :func:`segment`, and granularity after the fact

The default method is HCC+ (``method="hcc+"``); ``method="hcc"`` is the
paper, exact.  What each of HCC+'s cues contributes, measured by switching
it off (``make bench``; README, "What each cue adds"; F1 at 1/6 s on the
nine labelled recordings / worst of the nine synthetic regimes):

- the paper's HCC alone: 0.330 / 0.386.  It cuts every hold to pieces (the
  velocity at rest points anywhere) and never where movements hand over
  at less than a right angle;
- rests, each cut at both ends when long, once when shorter: 0.720 /
  0.640.  People label where a pause begins and where it ends; cut once,
  rests give 0.311 on the labels and 0 on long holds;
- a rest judged long by the stillness inside it (the movements' slow ends
  taken off), not only by its length: 0.636 -> 0.663 on the labels;
- a rest beside a small movement measured against that movement's peak:
  0.656 -> 0.663 on the labels;
- dips, the body slowing between two movements without stopping: the
  co-articulated regimes (0.640 -> 0.928 at the worst) for 0.075 of the
  labels' F1, since a hand also slows within one labelled reach;
- the hierarchy over those primitives at 45 degrees merges the dips across
  which the movement goes on the same way: 0.645 -> 0.663 on the labels,
  at 0.001 of the worst regime.  The paper's 90 degrees merges too much
  where movements hand over at 60-90 degrees (0.878 at the worst).

With its constants chosen inside each fold (bench/tune_hccplus.py) HCC+
scores 0.644 on recordings it was not tuned on, the paper's best method
(curvature) 0.549; it is first in every synthetic regime.
"""

from . import baselines, cosine, features, hcc, hccplus, lowpass, pca
from .pipeline import Segmentation, segment
from .settings import METHODS, Settings

__all__ = [
    "METHODS",
    "Segmentation",
    "Settings",
    "baselines",
    "cosine",
    "features",
    "hcc",
    "hccplus",
    "lowpass",
    "pca",
    "segment",
]
