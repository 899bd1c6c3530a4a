"""The batch script end to end: real worker processes, real BVH imports, real files written."""

from __future__ import annotations

import csv
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from testdata import BVH_FILES, DATA

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "mocapseg_batch.py"


def run_module(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mocapseg_batch", *args], cwd=ROOT, capture_output=True, text=True)


def rows(out: Path) -> dict[str, dict[str, str]]:
    with open(out / "summary.csv") as fh:
        return {r["take"]: r for r in csv.DictReader(fh)}


@pytest.fixture(scope="module")
def library(tmp_path_factory) -> Path:
    """The bundled takes in nested folders, plus a corrupt and an empty file."""
    lib = tmp_path_factory.mktemp("library")
    (lib / "walks").mkdir()
    for path in BVH_FILES:
        shutil.copy(path, lib / ("walks" if path.name.startswith("131") else ".") / path.name)
    text = (DATA / "12_01.bvh").read_text()
    (lib / "corrupt.bvh").write_text(text[: len(text) // 3].replace("CHANNELS 3", "CHANNELS 7", 2))
    (lib / "empty.bvh").write_text("")
    return lib


@pytest.fixture(scope="module")
def first_run(library, tmp_path_factory):
    out = tmp_path_factory.mktemp("out")
    proc = run_module("--jobs", "2", "--out", str(out), str(library))
    return proc, out


def test_every_take_gets_a_json_the_csv_and_a_blend(first_run) -> None:
    proc, out = first_run
    table = rows(out)
    good = [p.stem for p in BVH_FILES]
    assert set(table) == {*good, "corrupt", "empty"}
    for name in good:
        assert table[name]["status"] == "ok", table[name]
        data = json.loads((out / f"{name}.json").read_text())
        assert (out / f"{name}.blend").stat().st_size > 0
        assert data["frames"] == int(table[name]["frames"]) and data["fps"] == pytest.approx(120, rel=1e-5)
        assert len(data["boundaries"]["frames"]) == int(table[name]["boundaries"]) > 0
        assert data["parameters"]["cutoff_hz"] == 3.0 and data["parameters"]["method"] == "hcc"
        assert data["segments"][0][0] == data["frame_range"][0] and data["segments"][-1][1] == data["frame_range"][1]
    for line in proc.stdout.splitlines()[:-1]:
        assert line.startswith("[") and "/10]" in line  # a progress line per take


def test_bad_files_are_reported_by_name_and_fail_the_run(first_run) -> None:
    proc, out = first_run
    table = rows(out)
    assert proc.returncode == 1
    assert table["empty"]["status"] == "failed" and "empty.bvh" in table["empty"]["error"]
    assert table["corrupt"]["status"] == "failed" and "corrupt.bvh" in table["corrupt"]["error"]
    assert not (out / "corrupt.json").exists()


def test_boundaries_equal_a_direct_core_segment(first_run) -> None:
    import bpy

    from mocapseg import core
    from mocapseg.mocapseg_addon import pose_features

    _, out = first_run
    for name in ("131_03", "10_01"):
        bpy.ops.wm.read_homefile(use_empty=True)
        bpy.ops.import_anim.bvh(filepath=str(DATA / f"{name}.bvh"), update_scene_fps=True)
        take = pose_features.read(bpy.context.view_layer.objects.active)
        scene = bpy.context.scene
        seg = core.segment(take.features, scene.render.fps / scene.render.fps_base)
        data = json.loads((out / f"{name}.json").read_text())
        np.testing.assert_array_equal(data["boundaries"]["frames"], seg.boundaries + take.first_frame)
        np.testing.assert_allclose(data["boundaries"]["seconds"], seg.boundaries / seg.fps)


def test_reruns_skip_takes_that_are_up_to_date(tmp_path) -> None:
    src = tmp_path / "in"
    src.mkdir()
    for name in ("13_32.bvh", "12_01.bvh"):
        shutil.copy(DATA / name, src / name)
    out = tmp_path / "out"
    assert run_module("--out", str(out), str(src)).returncode == 0
    assert {r["status"] for r in rows(out).values()} == {"ok"}
    again = run_module("--out", str(out), str(src))
    assert again.returncode == 0
    assert {r["status"] for r in rows(out).values()} == {"skipped"}
    later = (out / "12_01.json").stat().st_mtime + 10
    os.utime(src / "12_01.bvh", (later, later))
    run_module("--out", str(out), str(src))
    assert {k: r["status"] for k, r in rows(out).items()} == {"12_01": "ok", "13_32": "skipped"}
    run_module("--force", "--out", str(out), str(src))
    assert {r["status"] for r in rows(out).values()} == {"ok"}


def test_blender_style_invocation_with_split_and_options(tmp_path) -> None:
    """Run the file as __main__ with Blender's argv, as ``blender --background --python SCRIPT -- ARGS`` does."""
    out = tmp_path / "out"
    argv = [
        "blender",
        "--background",
        "--python",
        str(SCRIPT),
        "--",
        "--out",
        str(out),
        "--split",
        "--nla",
        "--method",
        "velocity",
        "--cutoff-hz",
        "4",
        str(DATA / "13_32.bvh"),
    ]
    code = (
        "import runpy, sys, bpy\n"
        f"sys.argv = {argv!r}\n"
        f"try:\n    runpy.run_path({str(SCRIPT)!r}, run_name='__main__')\n"
        "except SystemExit as e:\n    sys.exit(e.code)\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    data = json.loads((out / "13_32.json").read_text())
    assert data["parameters"]["method"] == "velocity" and data["parameters"]["cutoff_hz"] == 4.0
    assert len(data["actions"]) == len(data["boundaries"]["frames"]) + 1


def test_options_are_the_settings_fields_with_their_defaults() -> None:
    from mocapseg import core

    proc = run_module("--help")
    assert proc.returncode == 0
    help_text = " ".join(proc.stdout.split())
    for name in core.settings.FIELDS:
        flag = "--" + name.replace("_", "-")
        assert flag in help_text
        assert f"(default: {core.settings.describe(name)['default']})" in help_text


def test_bad_settings_are_one_error_before_any_work(tmp_path) -> None:
    proc = run_module("--out", str(tmp_path / "o"), "--merge-angle", "200", str(DATA / "13_32.bvh"))
    assert proc.returncode == 2 and "merge_angle must lie between 0 and 180" in proc.stderr
    assert not (tmp_path / "o").exists()


def test_nothing_to_do_is_an_error(tmp_path) -> None:
    proc = run_module("--out", str(tmp_path / "o"), str(tmp_path))
    assert proc.returncode == 2 and "no BVH files" in proc.stderr
