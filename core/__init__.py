"""mocapseg core: low-level segmentation of motion-capture data.

A numpy/scipy engine with no Blender dependency, one module per stage of
Yang et al., "Low Level Segmentation of Motion Capture Data based on
Hierarchical Clustering with Cosine Distance":

- :mod:`.features`  joint rotations -> continuous feature rows
- :mod:`.lowpass`   zero-phase Butterworth low-pass
- :mod:`.tempo`     a take's tempo, and the cutoff that keeps it (HCC+)
- :mod:`.pca`       principal components up to a variance share (and a fast rhythm's own, HCC+)
- :mod:`.cosine`    velocities and cosine distance
- :mod:`.hcc`       hierarchical cosine clustering (the method), with every row's level in the hierarchy
- :mod:`.hccplus`   HCC+, the paper's hierarchy over where the body rests or slows (the default)
- :mod:`.cycles`    HCC+'s cut once a turn where a movement goes round without slowing (stirring)
- :mod:`.baselines` the paper's velocity and curvature baselines
- :mod:`.settings`  every parameter, its default and range, once
- :mod:`.pipeline`  the whole pipeline, :func:`segment`, and granularity and level after the fact
- :mod:`.kinds`     which primitives look alike; :func:`group` does it across takes
- :mod:`.repetitions` where each repetition of a repeated pattern of kinds starts, and which are loops
- :mod:`.activities` where one activity (a bout of one movement) gives way to another, and which are alike
- :mod:`.periods`   whether an activity comes back to itself, its period, and where each repetition starts
- :mod:`.mirror`    the left-right mirror of a pose, from the bones' names

The default method is HCC+ (``method="hcc+"``); ``method="hcc"`` is the
paper, exact.  What each of HCC+'s cues contributes, measured by switching
it off (``make bench``; README, "What each cue adds"; F1 at 1/6 s on the
labelled recordings of subject 1 and subject 2 / worst of the eleven
synthetic regimes):

- the paper's HCC alone: 0.330 and 0.578 / 0.388.  It cuts every hold to
  pieces (the velocity at rest points anywhere) and never where movements
  hand over at less than a right angle;
- rests, a pause cut at both ends, a shorter rest once: cut once, rests
  give 0.355 and 0.758 / 0.000.  Subject 1's labels mark both ends of a
  pause, subject 2's often one boundary inside it;
- each movement ending and starting at a tenth of its own peak speed, not
  where the take's rest threshold says: 0.722 -> 0.698, 0.700 -> 0.734 /
  0.863 -> 0.929;
- dips, the body slowing between two movements without stopping: the
  co-articulated regimes (0.574 -> 0.935 in deep overlap); deep dips never
  merged: 0.825 -> 0.929 where movements turn by any angle; the shallow ones
  left out of a take that mostly stops: 0.641 -> 0.698 on subject 1, since a
  hand also slows within one labelled reach;
- the hierarchy over those primitives at 30 degrees merges the shallow dips
  across which the movement goes on the same way: 0.694 -> 0.698 on subject
  1, for 0.007 of the worst regime (0.936 -> 0.929).

Every HCC+ cut has a strength on one scale (:mod:`.hccplus`): slowings below
90 degrees, rests from 90 to 180 by their length, so one granularity goes
from every primitive to the take's longest holds.  With its constants chosen
on one person (bench/tune_hccplus.py) HCC+ scores 0.679 on subject 1 and
0.734 on subject 2; it is first in every synthetic regime.
"""

from . import (
    activities,
    baselines,
    cosine,
    cycles,
    features,
    hcc,
    hccplus,
    kinds,
    lowpass,
    mirror,
    pca,
    periods,
    repetitions,
    tempo,
)
from .grouping import group
from .pipeline import Segmentation, segment
from .settings import METHODS, Settings

__all__ = [
    "METHODS",
    "Segmentation",
    "Settings",
    "activities",
    "baselines",
    "cosine",
    "cycles",
    "features",
    "group",
    "hcc",
    "hccplus",
    "kinds",
    "lowpass",
    "mirror",
    "pca",
    "periods",
    "repetitions",
    "segment",
    "tempo",
]
