"""Forward kinematics of a BVH file: where each joint is in the world, frame by frame.

The segmentation never sees positions; the benchmarks use them for a truth
the method cannot read, such as where a foot comes down.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from . import bvh


def positions(path: str | Path, names: tuple[str, ...]) -> tuple[dict[str, np.ndarray], float]:
    """World positions (frames x 3, the file's units and axes) of the joints ``names``, and the frame rate."""
    take = bvh.read(path)
    data, frames, joints = take.motion, len(take.motion), take.joints
    world_rot: list[Rotation] = []
    world_pos: list[np.ndarray] = []
    for j in joints:
        cols = dict(zip(j.channels, range(j.column, j.column + len(j.channels)), strict=True))
        # the file's channel order is the intrinsic rotation sequence, the reverse of Blender's order name
        local = (Rotation.from_euler(j.order[::-1], data[:, list(j.rotation_channels)], degrees=True)
                 if j.rotation_channels else Rotation.identity(frames))  # fmt: skip
        offset = np.tile(np.array(j.offset), (frames, 1))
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
    return {n: world_pos[index[n]] for n in names}, take.fps


def down(height: np.ndarray) -> np.ndarray:
    """Per frame, whether a foot at ``height`` is down: within a fifth of its range above its lowest (its range
    up to its 95th percentile, so one high kick does not stretch it)."""
    return height < height.min() + 0.2 * (np.percentile(height, 95) - height.min())
