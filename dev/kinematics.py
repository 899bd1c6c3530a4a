"""Forward kinematics of a BVH file: where each joint is in the world, frame by frame.

The segmentation never sees positions; the benchmarks use them for a truth
the method cannot read, such as where a foot comes down.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation


@dataclass(frozen=True)
class _Joint:
    name: str
    parent: int
    offset: np.ndarray
    channels: tuple[str, ...]
    column: int


def _hierarchy(text: str) -> list[_Joint]:
    joints: list[_Joint] = []
    stack: list[int] = []
    pending: dict | None = None
    column = 0
    end_site = False
    for line in text.splitlines():
        words = line.split()
        if not words:
            continue
        if words[0] in ("ROOT", "JOINT"):
            pending = {"name": words[1], "parent": stack[-1] if stack else -1}
        elif words[0] == "End":
            end_site = True
        elif words[0] == "{":
            if end_site:
                stack.append(-2)
            elif pending is not None:
                stack.append(len(joints))
        elif words[0] == "}":
            top = stack.pop()
            if top == -2:
                end_site = False
        elif words[0] == "OFFSET" and pending is not None and not end_site:
            pending["offset"] = np.array([float(w) for w in words[1:4]])
        elif words[0] == "CHANNELS" and pending is not None:
            channels = tuple(words[2:])
            joints.append(_Joint(pending["name"], pending["parent"], pending["offset"], channels, column))
            column += len(channels)
            pending = None
    return joints


def positions(path: str | Path, names: tuple[str, ...]) -> tuple[dict[str, np.ndarray], float]:
    """World positions (frames x 3, the file's units and axes) of the joints ``names``, and the frame rate."""
    text = Path(path).read_text(encoding="utf-8", errors="replace")
    head, _, motion = text.partition("MOTION")
    joints = _hierarchy(head)
    lines = motion.strip().splitlines()
    frames = int(lines[0].split(":")[1])
    fps = 1.0 / float(lines[1].split(":")[1])
    data = np.array([row.split() for row in lines[2 : 2 + frames]], dtype=np.float64)
    world_rot: list[Rotation] = []
    world_pos: list[np.ndarray] = []
    for j in joints:
        cols = dict(zip(j.channels, range(j.column, j.column + len(j.channels)), strict=True))
        rot_names = [c for c in j.channels if c.lower().endswith("rotation")]
        local = (Rotation.from_euler("".join(c[0].upper() for c in rot_names),
                                     data[:, [cols[c] for c in rot_names]], degrees=True)
                 if rot_names else Rotation.identity(frames))  # fmt: skip
        offset = np.tile(j.offset, (frames, 1))
        moved = [c for c in ("Xposition", "Yposition", "Zposition") if c in cols]
        if len(moved) == 3:
            offset = offset + data[:, [cols[c] for c in moved]]
        if j.parent < 0:
            world_rot.append(local)
            world_pos.append(offset)
        else:
            world_rot.append(world_rot[j.parent] * local)
            world_pos.append(world_pos[j.parent] + world_rot[j.parent].apply(offset))
    index = {j.name: i for i, j in enumerate(joints)}
    return {n: world_pos[index[n]] for n in names}, fps
