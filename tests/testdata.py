"""Where the bundled takes live."""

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
