"""A small BVH reader, so the engine can be tested and benchmarked on real takes without Blender.

Blender's own importer is what the add-on uses; this reader only returns the
per-joint Euler channels as stored in the file.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np


@dataclass(frozen=True)
class Joint:
    name: str
    rotation_channels: tuple[int, ...]  # column indices of the rotation channels, in file order
    order: str  # Blender's name for the Euler order the file's channel order means
    parent: int = -1  # index of the parent joint in ``Take.joints``; -1 for the root
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)  # from the parent, in the file's units
    channels: tuple[str, ...] = ()  # every channel's name, in file order
    column: int = 0  # the motion column of the first channel


@dataclass(frozen=True)
class Take:
    joints: tuple[Joint, ...]
    motion: np.ndarray  # frames x channels, as stored (degrees for rotations)
    fps: float

    def rotations(self, joint: Joint) -> np.ndarray:
        """A joint's Euler angles in radians, ordered X, Y, Z as Blender stores them."""
        axes = "XYZ"
        cols = dict(zip(joint.order[::-1], joint.rotation_channels))
        return np.radians(self.motion[:, [cols[a] for a in axes]])

    def columns(self) -> list[tuple[str, str]]:
        """Each quaternion feature column's joint and channel, as :func:`core.features.stack` lays them out."""
        return [(j.name, c) for j in self.joints if j.rotation_channels for c in "wxyz"]

    def bones(self) -> list[tuple[np.ndarray, str]]:
        """``(angles, order)`` per joint with rotations, the input of :func:`core.features.stack`."""
        return [(self.rotations(j), j.order) for j in self.joints if j.rotation_channels]


def read(path: str | Path) -> Take:
    """Parse a BVH file: hierarchy channels, motion block and frame rate."""
    text = Path(path).read_text(encoding="utf-8", errors="replace")
    head, sep, motion = text.partition("MOTION")
    if not sep:
        raise ValueError(f"{path}: no MOTION section")
    joints = []
    column = 0
    name = None
    offset = (0.0, 0.0, 0.0)
    stack: list[int] = []  # per open brace, the index the joint it opens gets (an End Site's is never made)
    for line in head.splitlines():
        words = line.split()
        if not words:
            continue
        if words[0] in ("ROOT", "JOINT"):
            name = words[1]
        elif words[0] == "{":
            stack.append(len(joints))
        elif words[0] == "}":
            stack.pop()
        elif words[0] == "OFFSET":
            offset = tuple(float(w) for w in words[1:4])
        elif words[0] == "CHANNELS":
            channels = words[2:]
            rot = [i for i, c in enumerate(channels) if c.lower().endswith("rotation")]
            axes = "".join(channels[i][0].upper() for i in rot)
            parent = stack[-2] if len(stack) > 1 else -1
            # file order ZYX means R = Rz Ry Rx: X applied first, Blender's "XYZ"
            joints.append(Joint(name or "?", tuple(column + i for i in rot), axes[::-1], parent, offset,
                                tuple(channels), column))  # fmt: skip
            column += len(channels)
    lines = motion.strip().splitlines()
    frames = int(lines[0].split(":")[1])
    frame_time = float(lines[1].split(":")[1])
    data = np.array([row.split() for row in lines[2 : 2 + frames]], dtype=np.float64)
    if data.shape != (frames, column):
        raise ValueError(f"{path}: expected {frames} x {column} motion values, got {data.shape}")
    return Take(tuple(joints), data, 1.0 / frame_time)
