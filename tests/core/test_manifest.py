"""The extension manifest bundles scipy for every Blender platform and both Python lines."""

from __future__ import annotations

import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tools"))

import build_extension  # noqa: E402


def test_wheels_cover_every_platform_and_python() -> None:
    manifest = tomllib.loads((ROOT / "blender_manifest.toml").read_text())
    assert manifest["id"] == "mocapseg" and manifest["blender_version_min"] == "4.2.0"
    assert manifest["license"] == ["SPDX:GPL-3.0-or-later"] and manifest["tags"] == ["Animation"]
    assert "permissions" not in manifest
    covered = {(build_extension.platform_of(w), Path(w).name.split("-")[2]) for w in manifest["wheels"]}
    assert covered == {(p, py) for p in manifest["platforms"] for py in ("cp311", "cp313")}
    assert all(Path(w).name.startswith("scipy-1.16.3-") for w in manifest["wheels"])


def test_build_leaves_out_tests_and_tooling() -> None:
    excluded = tomllib.loads((ROOT / "blender_manifest.toml").read_text())["build"]["paths_exclude_pattern"]
    for folder in ("/tests/", "/bench/", "/tools/", "/.venvs/", "/docs/"):
        assert folder in excluded
