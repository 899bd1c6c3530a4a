"""mocapseg core: low-level segmentation of motion-capture data.

A numpy/scipy engine with no Blender dependency, one module per stage of
Yang et al., "Low Level Segmentation of Motion Capture Data based on
Hierarchical Clustering with Cosine Distance":

- :mod:`.features`  joint rotations -> continuous feature rows
- :mod:`.lowpass`   zero-phase Butterworth low-pass
- :mod:`.pca`       principal components up to a variance share
- :mod:`.cosine`    velocities and cosine distance
- :mod:`.hcc`       hierarchical cosine clustering (the method); :mod:`.hcc_batches` its vectorised first
                    phase, :mod:`.hcc_walls` the rows that split a take into independent parts
- :mod:`.hccplus`   HCC told where the trajectory bends and rests (beyond the paper)
- :mod:`.baselines` the paper's velocity and curvature baselines
- :mod:`.evaluate`  precision / recall / F1 against reference boundaries
- :mod:`.segment`   the whole pipeline, :func:`segment`
"""

from . import baselines, cosine, evaluate, features, hcc, hccplus, lowpass, pca
from .segment import METHODS, Segmentation, segment

__all__ = [
    "METHODS",
    "Segmentation",
    "baselines",
    "cosine",
    "evaluate",
    "features",
    "hcc",
    "hccplus",
    "lowpass",
    "pca",
    "segment",
]
