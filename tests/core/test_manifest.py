"""The extension manifest: scipy for every Blender platform and both Python lines, and exactly the shipped files."""

from __future__ import annotations

import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
MANIFEST = tomllib.loads((ROOT / "blender_manifest.toml").read_text())
PLATFORM_TAGS = {"manylinux": "linux-x64", "win_amd64": "windows-x64", "win_arm64": "windows-arm64",
                 "macosx_12_0_arm64": "macos-arm64", "macosx_10_14_x86_64": "macos-x64"}  # fmt: skip


def test_wheels_cover_every_platform_and_python() -> None:
    covered = set()
    for wheel in MANIFEST["wheels"]:
        name = Path(wheel).name
        assert name.startswith("scipy-1.16.3-")
        platform = next(p for tag, p in PLATFORM_TAGS.items() if tag in name)
        covered.add((platform, name.split("-")[2]))
    assert covered == {(p, py) for p in MANIFEST["platforms"] for py in ("cp311", "cp313")}


def test_every_module_that_runs_in_blender_ships_and_nothing_else_does() -> None:
    shipped = set(MANIFEST["build"]["paths"])
    runtime = {p.relative_to(ROOT).as_posix() for d in ("core", "mocapseg_addon") for p in (ROOT / d).glob("*.py")}
    assert shipped == {"__init__.py", "LICENSE", *runtime}
    assert all((ROOT / p).is_file() for p in shipped)
