"""Build the extension zips: download the scipy wheels the manifest lists, then ``build --split-platforms``.

Run with a Python that has the ``bpy`` module (it drives Blender's own
extension CLI through ``bl_pkg``)::

    python tools/build_extension.py                       # every platform -> dist/
    python tools/build_extension.py --platform linux-x64  # one platform only

The build runs on a staged copy holding only the files the manifest's
``[build] paths`` name, so each zip holds those, the manifest and its
platform's wheels, nothing else.  With ``--platform`` the staged manifest
lists only that platform and its wheels, so a test or CI build downloads two
wheels instead of ten; the zip is the same one the full build makes for it.
"""

from __future__ import annotations

import argparse
import importlib
import re
import shutil
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MANIFEST = ROOT / "blender_manifest.toml"


def platform_of(wheel: str) -> str:
    """The Blender platform a wheel file is for, from its platform tag."""
    tag = Path(wheel).stem.split("-")[-1]
    if "manylinux" in tag or tag.startswith("linux"):
        return "linux-x64"
    if tag == "win_amd64":
        return "windows-x64"
    if tag == "win_arm64":
        return "windows-arm64"
    return "macos-arm64" if tag.endswith("arm64") else "macos-x64"


def download(wheel: str) -> None:
    """Fetch one wheel named in the manifest into ``wheels/`` unless it is there."""
    target = ROOT / wheel
    if target.exists():
        return
    name, version, python_tag, _abi, platform_tag = target.stem.split("-")
    platform_tag = platform_tag.split(".")[-1]  # the most specific of a compressed tag set
    python_version = f"{python_tag[2]}.{python_tag[3:]}"
    target.parent.mkdir(parents=True, exist_ok=True)
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "download",
            "--quiet",
            "--no-deps",
            "--only-binary=:all:",
            "--platform",
            platform_tag,
            "--python-version",
            python_version,
            "--dest",
            str(target.parent),
            f"{name}=={version}",
        ],
        check=True,
    )
    if not target.exists():
        raise SystemExit(f"pip did not produce {target.name}; the manifest's wheel name is out of date")


def stage(platforms: list[str], wheels: list[str], into: Path) -> Path:
    """A copy of the shipped files whose manifest lists only ``platforms`` and their wheels."""
    for name in tomllib.loads(MANIFEST.read_text())["build"]["paths"]:
        (into / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / name, into / name)
    for wheel in wheels:
        (into / wheel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / wheel, into / wheel)
    text = MANIFEST.read_text()
    text = re.sub(
        r"^platforms = \[.*?\]", "platforms = [" + ", ".join(f'"{p}"' for p in platforms) + "]", text, flags=re.M | re.S
    )
    text = re.sub(
        r"^wheels = \[.*?\]", "wheels = [\n" + "".join(f'  "{w}",\n' for w in wheels) + "]", text, flags=re.M | re.S
    )
    # the staged folder holds only the shipped files, so Blender's default exclusions suffice; and
    # ``[build] paths`` with wheels trips ``--split-platforms`` (it takes the first paths for the wheels)
    text = text[: text.index("[build]")]
    (into / MANIFEST.name).write_text(text)
    return into


def blender_cli(args: list[str]) -> None:
    import bpy  # noqa: F401  (loads Blender, which puts bl_pkg on the path: it must come first)

    bl_pkg = importlib.import_module("bl_pkg")

    if bl_pkg.cli_extension(args) != 0:
        raise SystemExit(f"blender extension {args[0]} failed")


def build(platforms: list[str] | None, out: Path) -> list[Path]:
    manifest = tomllib.loads(MANIFEST.read_text())
    wanted = platforms or manifest["platforms"]
    unknown = set(wanted) - set(manifest["platforms"])
    if unknown:
        raise SystemExit(f"unknown platform(s): {', '.join(sorted(unknown))}")
    wheels = [w for w in manifest["wheels"] if platform_of(w) in wanted]
    for wheel in wheels:
        download(wheel)
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        source = stage(wanted, wheels, Path(tmp))
        before = set(out.glob("*.zip"))
        blender_cli(["build", "--source-dir", str(source), "--output-dir", str(out), "--split-platforms"])
    zips = sorted(set(out.glob("*.zip")) - before) or sorted(out.glob("*.zip"))
    for z in zips:
        blender_cli(["validate", str(z)])
    return zips


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--platform", action="append", help="build only this Blender platform (repeatable)")
    parser.add_argument("--out", type=Path, default=ROOT / "dist", help="where the zips go (default: dist/)")
    args = parser.parse_args(argv)
    for z in build(args.platform, args.out):
        print(z)
    return 0


if __name__ == "__main__":
    sys.exit(main())
