"""Headless Blender fixtures: the extension is built, installed from its zip and enabled, as a user would.

``BLENDER_USER_RESOURCES`` must point at a scratch folder before ``bpy`` is
imported, so nothing here touches a real Blender configuration.
"""

from __future__ import annotations

import importlib
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

USER_RESOURCES = Path(tempfile.mkdtemp(prefix="mocapseg-user-"))
os.environ["BLENDER_USER_RESOURCES"] = str(USER_RESOURCES)

import bpy  # noqa: E402
import pytest  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def pytest_sessionfinish(session, exitstatus) -> None:
    """The scratch user folder holds the installed extension and its scipy (hundreds of MB): never leave it."""
    shutil.rmtree(USER_RESOURCES, ignore_errors=True)


@pytest.fixture(scope="session")
def extension_zip() -> Path:
    """The zip built the way the README builds one platform's, in a subprocess of this venv's Python."""
    out = USER_RESOURCES / "dist"
    command = [sys.executable, "tools/build_extension.py", "--platform", "linux-x64", "--out", str(out)]
    proc = subprocess.run(command, cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    zips = sorted(out.glob("*.zip"))
    assert [z.name for z in zips] == ["mocapseg-0.1.0-linux_x64.zip"]
    assert proc.stdout.splitlines()[-1] == str(zips[0])
    return zips[0]


@pytest.fixture(scope="session")
def ext(extension_zip: Path):
    """The installed extension package (``bl_ext.user_default.mocapseg``)."""
    result = bpy.ops.extensions.package_install_files(
        filepath=str(extension_zip), repo="user_default", enable_on_install=True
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
