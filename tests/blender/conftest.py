"""Headless Blender fixtures: the extension is built, installed from its zip and enabled, as a user would.

``BLENDER_USER_RESOURCES`` must point at a scratch folder before ``bpy`` is
imported, so nothing here touches a real Blender configuration.
"""

from __future__ import annotations

import importlib
import os
import sys
import tempfile
from pathlib import Path

USER_RESOURCES = Path(tempfile.mkdtemp(prefix="mocapseg-user-"))
os.environ["BLENDER_USER_RESOURCES"] = str(USER_RESOURCES)

import bpy  # noqa: E402
import pytest  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tools"))

import build_extension  # noqa: E402


@pytest.fixture(scope="session")
def ext():
    """The installed extension package (``bl_ext.user_default.mocapseg``)."""
    zips = build_extension.build(["linux-x64"], USER_RESOURCES / "dist")
    assert len(zips) == 1 and zips[0].name.endswith("linux_x64.zip")
    result = bpy.ops.extensions.package_install_files(
        filepath=str(zips[0]), repo="user_default", enable_on_install=True
    )
    assert result == {"FINISHED"}
    module = importlib.import_module("bl_ext.user_default.mocapseg")
    assert Path(module.__file__).is_relative_to(USER_RESOURCES)
    return module


@pytest.fixture
def fresh(ext):
    """An empty scene with the extension still enabled."""
    bpy.ops.wm.read_homefile(use_empty=True)
    return bpy.context.scene
