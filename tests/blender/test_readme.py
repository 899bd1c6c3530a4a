"""The README's Python API section, run the way it is written: install the zip into the bpy module, then the snippet."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys

from conftest import ROOT
from testdata import DATA


def blocks(section: str, language: str) -> list[str]:
    text = (ROOT / "README.md").read_text()
    body = text.split(f"## {section}\n", 1)[1].split("\n## ", 1)[0]
    return re.findall(rf"```{language}\n(.*?)```", body, flags=re.S)


def test_the_api_snippet_runs_after_the_install_command(extension_zip, tmp_path) -> None:
    install = next(b for b in blocks("Python API", "sh") if "install_zip.py" in b).strip()
    snippet = next(b for b in blocks("Python API", "python") if "api.segment" in b)
    (tmp_path / "dist").mkdir()
    shutil.copy(extension_zip, tmp_path / "dist" / extension_zip.name)
    env = {**os.environ, "BLENDER_USER_RESOURCES": str(tmp_path / "user")}
    shutil.copytree(ROOT / "tools", tmp_path / "tools")  # the README's paths are relative to the checkout
    command = install.replace(".venvs/dev/bin/python", sys.executable, 1)
    proc = subprocess.run(command, shell=True, cwd=tmp_path, env=env, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    take = (
        "import bpy\n"
        f"bpy.ops.import_anim.bvh(filepath={str(DATA / '131_03.bvh')!r}, update_scene_fps=True)\n"
    )
    check = ("\nprint('made', len(actions), 'from', seg.boundaries.size, 'and', coarser.boundaries.size)"
             "\nprint('loops', len(loops), len(reps.segments), len(library[0].kinds), len(seg.kinds))\n")
    proc = subprocess.run([sys.executable, "-c", take + snippet + check], cwd=tmp_path, env=env,
                          capture_output=True, text=True)  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-2000:]
    shutil.rmtree(tmp_path / "user")  # the installed extension and its scipy: hundreds of MB
    made, fine, coarse = (int(x) for x in re.findall(r"made (\d+) from (\d+) and (\d+)", proc.stdout)[0])
    assert made == coarse + 1 and 0 < coarse < fine
    pieces, segments, grouped, kinds = (int(x) for x in re.findall(r"loops (\d+) (\d+) (\d+) (\d+)", proc.stdout)[0])
    assert pieces == segments and grouped == kinds == fine + 1
