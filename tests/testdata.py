"""Where the bundled takes live."""

from pathlib import Path

DATA = Path(__file__).resolve().parent / "data"
BVH_FILES = sorted(DATA.glob("*.bvh"))
