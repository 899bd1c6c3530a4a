"""Where the bundled takes live."""

import warnings
from pathlib import Path

DATA = Path(__file__).resolve().parent / "data"
BVH_FILES = sorted(DATA.glob("*.bvh"))


def with_legs_swapped(text: str) -> str:
    """A BVH file's text with its root's first two joints (CMU: the left and the right hip) and everything
    below them listed the other way round, hierarchy and motion columns alike: the same take and the same
    bones, read in another order."""
    lines = text.splitlines()
    motion = next(i for i, line in enumerate(lines) if line.strip() == "MOTION")
    depth, channels, blocks = 0, 0, []  # blocks: [first line, last line, first channel, channels] at depth 1
    for i, line in enumerate(lines[:motion]):
        word = line.split()[0] if line.split() else ""
        if word == "JOINT" and depth == 1:
            blocks.append([i, None, channels, 0])
        if word == "CHANNELS":
            channels += int(line.split()[1])
        depth += (word == "{") - (word == "}")
        if word == "}" and depth == 1 and blocks and blocks[-1][1] is None:
            blocks[-1][1] = i
            blocks[-1][3] = channels - blocks[-1][2]
    (a0, a1, ac, an), (b0, b1, bc, bn) = blocks[:2]
    assert a1 + 1 == b0 and ac + an == bc, "the two joints must follow each other"
    head = lines[:a0] + lines[b0 : b1 + 1] + lines[a0 : a1 + 1] + lines[b1 + 1 : motion + 3]
    rows = []
    for line in lines[motion + 3 :]:
        v = line.split()
        rows.append(" ".join(v[:ac] + v[bc : bc + bn] + v[ac : ac + an] + v[bc + bn :]) if v else line)
    return "\n".join(head + rows) + "\n"


def with_a_turned_copy(text: str, degrees: float = 90.0) -> str:
    """A BVH file's text with its motion played twice: as it is, then with the whole body turned by ``degrees``
    about the vertical (BVH's Y): the root's rotation and position turned, every other joint as it was."""
    import numpy as np
    from scipy.spatial.transform import Rotation

    lines = text.splitlines()
    motion = next(i for i, line in enumerate(lines) if line.strip() == "MOTION")
    root = next(line.split() for line in lines[:motion] if line.split()[:1] == ["CHANNELS"])
    names = root[2:]
    assert names[:3] == ["Xposition", "Yposition", "Zposition"], "the root must lead with its position"
    order = "".join(n[0] for n in names[3:6])
    rows = np.array([[float(v) for v in line.split()] for line in lines[motion + 3 :] if line.strip()])
    turn = Rotation.from_euler("y", degrees, degrees=True)
    again = rows.copy()
    again[:, 0:3] = turn.apply(rows[:, 0:3])
    with warnings.catch_warnings():  # a root leaning 90 degrees has no unique Euler triple: any one will do
        warnings.simplefilter("ignore", UserWarning)
        again[:, 3:6] = (turn * Rotation.from_euler(order, rows[:, 3:6], degrees=True)).as_euler(order, degrees=True)
    head = [*lines[: motion + 1], f"Frames: {2 * len(rows)}", lines[motion + 2]]
    body = [" ".join(f"{v:.5f}" for v in row) for row in (*rows, *again)]
    return "\n".join(head + body) + "\n"
