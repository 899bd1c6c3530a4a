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
