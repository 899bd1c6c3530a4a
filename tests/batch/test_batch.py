"""The batch script end to end: real worker processes, real BVH imports, real files, real crashes."""

from __future__ import annotations

import csv
import json
import os
import re
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from testdata import BVH_FILES, DATA, with_legs_swapped

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "mocapseg_batch.py"
ZSTD = b"\x28\xb5\x2f\xfd"  # Blender 5 compresses .blend files
ODD_NAME = os.fsdecode(b"caf\xe9 take.bvh")  # not valid UTF-8


def run_module(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mocapseg_batch", *args], cwd=ROOT, capture_output=True,
                          text=True, errors="replace", env=env)  # fmt: skip


def with_value(text: str, row: int, column: int, value: str) -> str:
    """A BVH file's text with one motion value (0-based frame ``row`` and ``column``) replaced by ``value``."""
    lines = text.splitlines()
    at = next(i for i, line in enumerate(lines) if line.strip() == "MOTION") + 3 + row
    words = lines[at].split()
    words[column] = value
    lines[at] = " ".join(words)
    return "\n".join(lines) + "\n"


def rows(out: Path) -> dict[str, dict[str, str]]:
    with open(out / "summary.csv", encoding="utf-8") as fh:
        return {r["take"]: r for r in csv.DictReader(fh)}


def strict(path: Path) -> dict:
    def no_constants(name: str):
        raise ValueError(f"{path} holds {name}")

    return json.loads(path.read_text(), parse_constant=no_constants)


@pytest.fixture(scope="module")
def library(tmp_path_factory) -> Path:
    """The bundled takes in nested folders, with every kind of bad input beside them."""
    lib = tmp_path_factory.mktemp("library")
    (lib / "walks" / "deep").mkdir(parents=True)
    for path in BVH_FILES:
        shutil.copy(path, lib / ("walks" if path.name.startswith("131") else ".") / path.name)
    shutil.copy(DATA / "13_32.bvh", lib / "walks" / "deep" / "13_32.bvh")  # the same name one level down
    text = (DATA / "12_01.bvh").read_text()
    (lib / "truncated.bvh").write_text(text[: len(text) // 3])
    (lib / "garbage.bvh").write_text(text.replace("OFFSET", "OFFSET x y z", 1))
    (lib / "negative.bvh").write_text(re.sub(r"Frame Time:\s*", "Frame Time: -", text, count=1))
    (lib / "empty.bvh").write_text("")
    (lib / "nan.bvh").write_text(with_value(text, row=100, column=9, value="nan"))  # line 288: LeftUpLeg Zrotation
    os.symlink("loop.bvh", lib / "loop.bvh")  # a symlink loop named like a take
    os.symlink("..", lib / "walks" / "up")  # a folder loop
    shutil.copy(DATA / "13_32.bvh", os.path.join(os.fsencode(lib), os.fsencode(ODD_NAME)))
    return lib


@pytest.fixture(scope="module")
def first_run(library, tmp_path_factory):
    out = tmp_path_factory.mktemp("out")
    proc = run_module("--jobs", "2", "--out", str(out), str(library))
    return proc, out


def test_every_good_take_gets_its_outputs_under_its_own_path(first_run) -> None:
    proc, out = first_run
    table = rows(out)
    good = ["01_01", "10_01", "12_01", "13_32", "cmuGolf", "walks/131_01", "walks/131_02", "walks/131_03",
            "walks/deep/13_32", "caf\\xe9 take"]  # fmt: skip
    for name in good:
        assert table[name]["status"] == "ok", table[name]
    for name in good[:-1]:
        data = strict(out / f"{name}.json")
        assert (out / f"{name}.blend").read_bytes().startswith((b"BLENDER", ZSTD))
        assert data["fps"] == 120.0  # the importer's 120.00048, rounded to the common rate it is
        assert len(data["boundaries"]["frames"]) == int(table[name]["boundaries"]) > 0
        assert data["segments"][0][0] == data["frame_range"][0] and data["segments"][-1][1] == data["frame_range"][1]
    assert sum(line.startswith("[") for line in proc.stdout.splitlines()) == len(table)


def test_each_bad_input_is_its_own_failed_row_with_the_cause(first_run) -> None:
    proc, out = first_run
    table = rows(out)
    assert proc.returncode == 1
    causes = {
        "empty": "the file is empty",
        "truncated": "truncated: the header promises 524 frames, the file holds",
        "negative": "Frame Time -0.0083333 is not a positive number of seconds",
        "loop": "Too many levels of symbolic links",
        "garbage": "Blender's BVH importer failed",
        "nan": "line 288: LeftUpLeg Zrotation is nan, not a number",
    }
    for name, cause in causes.items():
        assert table[name]["status"] == "failed" and cause in table[name]["error"], table[name]
        assert not (out / f"{name}.json").exists()
    assert "Location:" not in table["garbage"]["error"] and "bpy/ops.py" not in table["garbage"]["error"]
    assert not list(out.rglob(".*partial*"))  # nothing half-written left behind


def test_boundaries_equal_a_direct_core_segment(first_run) -> None:
    import bpy

    from mocapseg import core
    from mocapseg.mocapseg_addon import pose_features

    _, out = first_run
    for name in ("walks/131_03", "10_01"):
        bpy.ops.wm.read_factory_settings(use_empty=True)
        bpy.ops.import_anim.bvh(filepath=str(DATA / f"{Path(name).name}.bvh"), update_scene_fps=True)
        take = pose_features.read(bpy.context.view_layer.objects.active)
        seg = core.segment(take.features, 120.0)
        data = strict(out / f"{name}.json")
        np.testing.assert_array_equal(data["boundaries"]["frames"], seg.boundaries + take.first_frame)
        np.testing.assert_allclose(data["boundaries"]["seconds"], seg.boundaries / 120.0)
    bpy.ops.wm.open_mainfile(filepath=str(out / "01_01.blend"))
    scene = bpy.context.scene
    first, last = strict(out / "01_01.json")["frame_range"]
    assert scene.frame_start <= first and scene.frame_end >= last == 2752  # imported with the take's duration
    assert scene.render.fps / scene.render.fps_base == 120.0


def test_reruns_skip_only_what_is_really_up_to_date(tmp_path) -> None:
    src, out = tmp_path / "in", tmp_path / "out"
    src.mkdir()
    for name in ("13_32.bvh", "12_01.bvh"):
        shutil.copy(DATA / name, src / name)
    assert run_module("--out", str(out), "--plots", str(src)).returncode == 0
    assert {r["status"] for r in rows(out).values()} == {"ok"} and (out / "12_01.png").exists()

    def statuses(*extra: str) -> dict[str, str]:
        proc = run_module("--out", str(out), *extra, str(src))
        assert proc.returncode == 0, proc.stderr[-2000:]
        return {k: r["status"] for k, r in rows(out).items()}

    assert statuses("--plots") == {"12_01": "skipped", "13_32": "skipped"}
    assert statuses("--plots", "--cutoff-hz", "5") == {"12_01": "ok", "13_32": "ok"}  # a setting changed
    assert (out / "12_01.png").exists()
    assert statuses("--cutoff-hz", "5") == {"12_01": "ok", "13_32": "ok"}  # --plots dropped: the PNGs go
    assert not (out / "12_01.png").exists()
    assert statuses("--cutoff-hz", "5", "--split") == {"12_01": "ok", "13_32": "ok"}
    # same size and modification time, other content: the hash tells
    path = src / "12_01.bvh"
    st = path.stat()
    text = path.read_text()
    path.write_text(text.replace("0.0083333", "0.0083334", 1))
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns))
    assert statuses("--cutoff-hz", "5", "--split") == {"12_01": "ok", "13_32": "skipped"}
    (out / "13_32.blend").write_bytes(b"")  # an output that is not whole
    (out / "12_01.json").write_text((out / "12_01.json").read_text()[:100])  # a truncated JSON
    assert statuses("--cutoff-hz", "5", "--split") == {"12_01": "ok", "13_32": "ok"}
    assert statuses("--cutoff-hz", "5", "--split", "--force") == {"12_01": "ok", "13_32": "ok"}


def test_names_do_not_depend_on_the_order_of_the_inputs_and_files_run_once(tmp_path) -> None:
    for folder in ("a", "b"):
        (tmp_path / folder).mkdir()
    shutil.copy(DATA / "13_32.bvh", tmp_path / "a" / "take.bvh")
    shutil.copy(DATA / "12_01.bvh", tmp_path / "b" / "take.bvh")
    out = tmp_path / "out"
    a, b = str(tmp_path / "a"), str(tmp_path / "b")
    first = run_module("--out", str(out), a, b, a + "/take.bvh")
    assert first.returncode == 0, first.stderr
    assert {k: r["status"] for k, r in rows(out).items()} == {"a/take": "ok", "b/take": "ok"}
    again = run_module("--out", str(out), b, a)
    assert {k: r["status"] for k, r in rows(out).items()} == {"a/take": "skipped", "b/take": "skipped"}
    assert strict(out / "a/take.json")["frames"] == 337 and strict(out / "b/take.json")["frames"] == 524
    assert again.returncode == 0
    # a later run over other takes adds them to the summary, which keeps the earlier ones
    assert run_module("--out", str(out), str(DATA / "13_32.bvh")).returncode == 0
    assert set(rows(out)) == {"a/take", "b/take", "13_32"}


def test_a_crashed_or_stuck_worker_costs_only_its_take(tmp_path) -> None:
    src = tmp_path / "in"
    src.mkdir()
    for name in ("13_32.bvh", "12_01.bvh", "10_01.bvh", "01_01.bvh"):
        shutil.copy(DATA / name, src / name)
    env = {**os.environ, "MOCAPSEG_BATCH_TEST_CRASH": "12_01"}
    proc = run_module("--out", str(tmp_path / "out"), "--jobs", "1", str(src), env=env)
    table = rows(tmp_path / "out")
    assert proc.returncode == 1
    assert table["12_01"]["status"] == "failed" and "killed by signal 9" in table["12_01"]["error"]
    assert {table[k]["status"] for k in ("13_32", "10_01", "01_01")} == {"ok"}  # a new worker took over
    proc = run_module("--out", str(tmp_path / "slow"), "--jobs", "1", "--timeout", "0.5", str(src / "01_01.bvh"))
    assert proc.returncode == 1 and "timed out after 0.5 s" in rows(tmp_path / "slow")["01_01"]["error"]


def test_timeout_counts_the_takes_own_work_not_blenders_start_up(tmp_path) -> None:
    """13_32 takes well under a second of work; starting Blender and mocapseg takes more than that."""
    proc = run_module("--out", str(tmp_path / "out"), "--jobs", "1", "--timeout", "3", str(DATA / "13_32.bvh"))
    assert proc.returncode == 0, proc.stdout[-2000:]
    assert rows(tmp_path / "out")["13_32"]["status"] == "ok"


def partials(folder: Path) -> list[Path]:
    return [p for p in folder.rglob("*") if ".partial-" in p.name]


@pytest.mark.parametrize(("sig", "code", "group"), [(signal.SIGINT, 130, True), (signal.SIGINT, 130, False),
                                                    (signal.SIGTERM, 143, False)])  # fmt: skip
def test_a_signal_stops_the_run_with_a_summary_of_what_was_done(tmp_path, sig, code: int, group: bool) -> None:
    """Ctrl-C in a terminal signals the whole process group; ``kill`` signals the parent alone."""
    src = tmp_path / "in"
    src.mkdir()
    for i in range(8):
        shutil.copy(DATA / "13_32.bvh", src / f"take{i}.bvh")
    out = tmp_path / "out"
    out.mkdir()
    (out / ".take7.partial-4242.blend@").write_bytes(b"BLENDER")  # what a killed run leaves
    (out / ".summary.csv.partial-4242").write_text("take\n")
    proc = subprocess.Popen([sys.executable, "-m", "mocapseg_batch", "--out", str(out), "--jobs", "1", str(src)],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)  # fmt: skip
    first = proc.stdout.readline()
    while not first.startswith("[1/8]"):
        first = proc.stdout.readline()
        assert first, proc.stderr.read()
    (os.killpg if group else os.kill)(proc.pid, sig)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == code, stdout + stderr
    assert "Traceback" not in stderr and "KeyboardInterrupt" not in stderr, stderr
    assert f"stopped by {signal.Signals(sig).name}" in stdout
    table = rows(out)
    done = [k for k, r in table.items() if r["status"] == "ok"]
    assert f"stopped by {signal.Signals(sig).name}: {len(done)} of 8 takes done" in stdout
    assert 1 <= len(done) < 8 and all((out / f"{k}.json").exists() and (out / f"{k}.blend").exists() for k in done)
    assert {r["status"] for r in table.values()} <= {"ok", "interrupted"}
    assert not partials(out), partials(out)
    # the next run finishes the rest and skips what was done
    again = run_module("--out", str(out), "--jobs", "1", str(src))
    assert again.returncode == 0 and again.stdout.count(": skipped") == len(done), again.stdout
    assert {r["status"] for r in rows(out).values()} <= {"ok", "skipped"} and len(rows(out)) == 8


def test_jobs_are_at_most_one_per_core(tmp_path) -> None:
    proc = run_module("--out", str(tmp_path / "out"), "--jobs", "1000", str(DATA / "13_32.bvh"))
    assert proc.returncode == 0
    assert f"--jobs 1000 on {os.cpu_count()} cores: running {os.cpu_count()} workers" in proc.stdout


def test_the_module_runs_from_any_folder_and_says_when_mocapseg_is_missing(tmp_path) -> None:
    proc = subprocess.run([sys.executable, "-m", "mocapseg_batch", "--out", "o", str(DATA / "13_32.bvh")],
                          cwd=tmp_path, capture_output=True, text=True)  # fmt: skip
    assert proc.returncode == 0 and (tmp_path / "o" / "13_32.blend").exists(), proc.stderr[-2000:]
    missing = "import sys, runpy; sys.modules['mocapseg'] = None; sys.argv = ['mocapseg_batch', 'x.bvh']; "
    missing += f"runpy.run_path({str(SCRIPT)!r}, run_name='__main__')"
    proc = subprocess.run([sys.executable, "-c", missing], cwd=tmp_path, capture_output=True, text=True)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "mocapseg is not installed" in proc.stderr


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--jobs", "0"], "--jobs 0: at least one worker"),
        (["--worker-takes", "-1"], "--worker-takes -1: 0 (never restart a worker) or a positive count"),
        (["--timeout", "0"], "--timeout 0: a positive number of seconds"),
        (["--nla"], "--nla lays out the primitives of --split"),
        (["--export", "gltf"], "--export writes one clip per primitive action: add --split"),
        (["--bones", "SELECTED"], "a batch has no bone selection"),
        (["--fps", "nan"], "--fps must be 0"),
        (["--fps", "-30"], "--fps must be 0"),
        (["--merge-angle", "200"], "merge_angle must lie between 0 and 180"),
        (["--marker-prefix", ""], "--marker-prefix must not be empty"),
        (["--name-template", "{shot}"], "is not valid"),
    ],
)
def test_bad_options_are_one_error_before_any_work(tmp_path, extra: list[str], message: str) -> None:
    proc = run_module("--out", str(tmp_path / "o"), *extra, str(DATA / "13_32.bvh"))
    assert proc.returncode == 2 and message in proc.stderr, proc.stderr
    assert not (tmp_path / "o").exists() or not any((tmp_path / "o").iterdir())


def test_an_out_that_is_a_file_or_nothing_to_do_is_a_usage_error(tmp_path) -> None:
    (tmp_path / "file").write_text("x")
    proc = run_module("--out", str(tmp_path / "file"), str(DATA / "13_32.bvh"))
    assert proc.returncode == 2 and "is a file, not a folder" in proc.stderr
    # a folder that cannot be made
    proc = run_module("--out", str(tmp_path / "file" / "sub"), str(DATA / "13_32.bvh"))
    assert proc.returncode == 2 and "cannot be written: Not a directory" in proc.stderr


def test_a_read_only_out_is_a_usage_error(tmp_path) -> None:
    """Read-only even for root, as the tests run: the immutable attribute."""
    locked = tmp_path / "locked"
    locked.mkdir()
    if subprocess.run(["chattr", "+i", str(locked)], capture_output=True).returncode != 0:
        pytest.skip("this file system cannot make a folder immutable (chattr +i)")
    try:
        proc = run_module("--out", str(locked), str(DATA / "13_32.bvh"))
    finally:
        subprocess.run(["chattr", "-i", str(locked)], check=True)
    assert proc.returncode == 2 and f"--out {locked} cannot be written" in proc.stderr, proc.stderr
    assert not any(locked.iterdir())
    proc = run_module("--out", str(tmp_path / "o"), str(tmp_path / "nothing"))
    assert proc.returncode == 1 and "No such file" in rows(tmp_path / "o")["nothing"]["error"]
    (tmp_path / "none").mkdir()
    proc = run_module("--out", str(tmp_path / "o2"), str(tmp_path / "none"))
    assert proc.returncode == 2 and "no BVH files" in proc.stderr


def test_blender_style_invocation_with_split_gltf_and_fbx_clips(tmp_path) -> None:
    """Run the file as __main__ with Blender's argv, as ``blender --background --python SCRIPT -- ARGS`` does."""
    out = tmp_path / "out"
    argv = ["blender", "--background", "--python", str(SCRIPT), "--", "--out", str(out), "--split", "--method",
            "velocity", "--export", "gltf", "--export", "fbx", str(DATA / "13_32.bvh")]  # fmt: skip
    code = (
        "import runpy, sys, bpy\n"
        f"sys.argv = {argv!r}\n"
        f"try:\n    runpy.run_path({str(SCRIPT)!r}, run_name='__main__')\n"
        "except SystemExit as e:\n    sys.exit(e.code)\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    data = strict(out / "13_32.json")
    assert data["parameters"]["method"] == "velocity"
    primitives = data["actions"]
    assert len(primitives) == len(data["boundaries"]["frames"]) + 1
    lengths = {name: (b - a) / data["fps"] for name, (a, b) in zip(primitives, data["segments"])}
    # a plain JSON parse of the glTF: one animation per primitive, named like it, as long as it
    gltf = strict(out / "13_32.gltf")
    assert sorted(a["name"] for a in gltf["animations"]) == sorted(primitives)
    for animation in gltf["animations"]:
        times = [gltf["accessors"][s["input"]] for s in animation["samplers"]]
        duration = max(t["max"][0] for t in times) - min(t["min"][0] for t in times)
        assert duration == pytest.approx(lengths[animation["name"]], abs=1.5 / data["fps"])
    assert (out / "13_32.fbx").read_bytes().startswith(b"Kaydara FBX Binary")
    # and Blender's own glTF importer reads the same clips back
    check = (
        "import bpy\n"
        "bpy.ops.wm.read_factory_settings(use_empty=True)\n"
        f"bpy.ops.import_scene.gltf(filepath={str(out / '13_32.gltf')!r})\n"
        "fps = bpy.context.scene.render.fps / bpy.context.scene.render.fps_base\n"
        "print({a.name: (a.frame_range[1] - a.frame_range[0]) / fps for a in bpy.data.actions})\n"
    )
    proc = subprocess.run([sys.executable, "-c", check], capture_output=True, text=True)
    imported = eval(proc.stdout.strip().splitlines()[-1])
    assert sorted(imported) == sorted(primitives)
    for name, seconds in imported.items():
        assert seconds == pytest.approx(lengths[name], abs=1.5 / data["fps"])


def test_options_are_the_settings_fields_with_their_defaults() -> None:
    from mocapseg import core

    proc = run_module("--help")
    assert proc.returncode == 0
    help_text = " ".join(proc.stdout.split())
    for name in core.settings.FIELDS:
        flag = "--" + name.replace("_", "-")
        assert flag in help_text
        default = core.settings.describe(name)["default"]
        assert f"(default: {'the method' + chr(39) + 's own' if default is None else default})" in help_text
    assert "Exit status: 0" in help_text


def test_the_readme_batch_lines_run_as_written(tmp_path) -> None:
    """Each ``.venvs/dev/bin/python -m mocapseg_batch`` line of the README's Batch section, from a folder
    holding ``takes/`` (two bundled takes) and ``more/take.bvh``, with this venv's Python."""
    text = (ROOT / "README.md").read_text()
    section = text[text.index("## Batch") :]
    block = section[section.index("```sh") + 5 : section.index("```", section.index("```sh") + 5)]
    lines = [line.split()[1:] for line in block.splitlines() if line.startswith(".venvs/dev/bin/python -m")]
    assert len(lines) == 3
    (tmp_path / "takes").mkdir()
    (tmp_path / "more").mkdir()
    for name in ("12_01", "13_32"):
        shutil.copy(DATA / f"{name}.bvh", tmp_path / "takes" / f"{name}.bvh")
    shutil.copy(DATA / "13_32.bvh", tmp_path / "more" / "take.bvh")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    for argv in lines:
        proc = subprocess.run([sys.executable, *argv], cwd=tmp_path, capture_output=True, text=True, env=env)
        assert proc.returncode == 0, proc.stderr[-2000:]
    assert set(rows(tmp_path / "out")) == {"12_01", "13_32", "take"}  # a file given by itself: its name
    assert strict(tmp_path / "out" / "12_01.json")["parameters"]["method"] == "hcc"
    assert (tmp_path / "clips" / "13_32.gltf").exists() and (tmp_path / "clips" / "13_32.fbx").exists()
    assert strict(tmp_path / "reps" / "12_01.json")["level"] == "repetition"
    assert set(strict(tmp_path / "reps" / "library.json")["takes"]) == {"12_01", "13_32"}


def test_repetitions_and_a_library_of_kinds_across_the_run(tmp_path) -> None:
    takes = tmp_path / "takes"
    takes.mkdir()
    for name in ("12_01", "131_01", "131_02"):
        shutil.copy(DATA / f"{name}.bvh", takes / f"{name}.bvh")
    # the walk again, from a file listing the right leg before the left: the same bones in another order
    (takes / "12_01_legs.bvh").write_text(with_legs_swapped((DATA / "12_01.bvh").read_text()))
    out = tmp_path / "out"
    proc = run_module("--jobs", "2", "--level", "repetition", "--library", "--out", str(out), str(takes))
    assert proc.returncode == 0, proc.stderr
    assert "(2 skeletons, each with kinds of its own)" in proc.stdout
    walk = strict(out / "12_01.json")
    assert walk["level"] == "repetition"
    n = len(walk["segments"])
    assert len(walk["kinds"]) == len(walk["repetitions"]) == len(walk["loops"]) == len(walk["bouts"]) == n
    assert max(walk["repetitions"]) >= 2
    table = rows(out)
    assert int(table["12_01"]["repetitions"]) == sum(1 for r in walk["repetitions"] if r) >= 2
    assert int(table["12_01"]["loops"]) == sum(1 for r, loop in zip(walk["repetitions"], walk["loops"]) if r and loop)
    library = strict(out / "library.json")
    assert set(library["takes"]) == {"12_01", "12_01_legs", "131_01", "131_02"}
    # the CMU walks of two conversions name their bones otherwise (LeftUpLeg, LeftHip): two skeletons, whose
    # kinds are apart; bones read in another order are one skeleton, and the same take gets the same kinds
    skeletons = {tuple(s["takes"]): s["bones"] for s in library["skeletons"]}
    assert set(skeletons) == {("12_01", "12_01_legs"), ("131_01", "131_02")}
    assert "LeftUpLeg" in skeletons["12_01", "12_01_legs"] and "LeftHip" in skeletons["131_01", "131_02"]
    assert library["takes"]["12_01_legs"] == library["takes"]["12_01"]
    assert not set(library["takes"]["12_01"]) & set(library["takes"]["131_01"] + library["takes"]["131_02"])
    for kind in library["kinds"]:
        assert set(kind["takes"]) <= set(library["skeletons"][kind["skeleton"]]["takes"])
    # the library says of each take what its JSON says: the segments one kind there are one kind here
    for name, kinds in library["takes"].items():
        own = strict(out / f"{name}.json")["kinds"]
        assert len(set(zip(own, kinds))) == len(set(own)) == len(set(kinds)), (name, own, kinds)
    sizes = {name: len(strict(out / f"{name}.json")["segments"]) for name in library["takes"]}
    assert {k: len(v) for k, v in library["takes"].items()} == sizes
    assert sum(k["count"] for k in library["kinds"]) == sum(sizes.values())
    for kind in library["kinds"]:
        rep = kind["representative"]
        assert library["takes"][rep["take"]][rep["segment"]] == kind["kind"]
        assert sum(len(v) for v in kind["takes"].values()) == kind["count"]
    # a take whose library record an earlier version wrote, without its bones or its mean pose, is made again,
    # the others kept
    old = strict(out / "131_01.json")
    del old["library"]["columns"], old["library"]["centre"]
    (out / "131_01.json").write_text(json.dumps(old))
    proc = run_module("--jobs", "2", "--level", "repetition", "--library", "--out", str(out), str(takes))
    assert proc.returncode == 0, proc.stderr
    assert {k: r["status"] for k, r in rows(out).items()} == {"12_01": "skipped", "12_01_legs": "skipped",
                                                              "131_01": "ok", "131_02": "skipped"}  # fmt: skip
    assert strict(out / "library.json")["takes"] == library["takes"]
    # at the activity level the library's kinds are the activities' kinds across the takes, as Group Takes
    # gives them (core.grouping.activity_kinds_by_skeleton): the walk and its reordered copy alike
    acts = tmp_path / "acts"
    proc = run_module("--jobs", "2", "--level", "activity", "--library", "--out", str(acts), str(takes))
    assert proc.returncode == 0, proc.stderr
    grouped = strict(acts / "library.json")["takes"]
    assert grouped["12_01"] == grouped["12_01_legs"]
    for name, kinds in grouped.items():
        own = strict(acts / f"{name}.json")["kinds"]
        assert len(kinds) == len(own) and len(set(zip(own, kinds))) == len(set(own)), (name, own, kinds)
    # a run without --library that segments the takes otherwise leaves no library.json describing the old
    # segments; one that keeps them leaves it
    proc = run_module("--jobs", "2", "--level", "repetition", "--out", str(out), str(takes))
    assert proc.returncode == 0 and strict(out / "library.json")["takes"] == library["takes"], proc.stdout
    proc = run_module("--jobs", "2", "--level", "primitive", "--out", str(out), str(takes / "131_02.bvh"))
    assert proc.returncode == 0, proc.stderr
    assert not (out / "library.json").exists()
    assert "removed" in proc.stdout and "take 131_02 was segmented again" in proc.stdout
