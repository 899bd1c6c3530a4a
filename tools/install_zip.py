"""Install an extension zip into Blender as a Python module (the bpy package), as Blender's own installer does.

    python tools/install_zip.py dist/mocapseg-0.1.0-linux_x64.zip

Run it with the Python that has ``bpy``; the extension lands in that
Blender's user folder (``$BLENDER_USER_RESOURCES`` when set), after which
``import bpy`` followed by ``from bl_ext.user_default.mocapseg ...`` works
in any later session.
"""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path


def main(argv: list[str]) -> int:
    if len(argv) != 1 or not Path(argv[0]).is_file():
        print("usage: python tools/install_zip.py EXTENSION.zip", file=sys.stderr)
        return 2
    import bpy

    result = bpy.ops.extensions.package_install_files(
        filepath=str(Path(argv[0]).resolve()), repo="user_default", enable_on_install=True
    )
    if result != {"FINISHED"}:
        print(f"install_zip: Blender did not install {argv[0]}", file=sys.stderr)
        return 1
    print(f"installed {argv[0]} into {bpy.utils.user_resource('EXTENSIONS')}", flush=True)
    return 0


if __name__ == "__main__":
    code = main(sys.argv[1:])
    sys.stdout.flush()
    sys.stderr.flush()
    # Blender 4.2 as a module crashes while shutting down after an install; everything is on disk by now,
    # but for the temporary folder Blender would have removed on the way out
    if "bpy" in sys.modules:
        shutil.rmtree(sys.modules["bpy"].app.tempdir, ignore_errors=True)
    os._exit(code)
