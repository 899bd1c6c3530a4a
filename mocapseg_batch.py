"""Batch segmentation of BVH takes with mocapseg.

    blender --background --python mocapseg_batch.py -- [options] FILES_OR_FOLDERS...
    python -m mocapseg_batch [options] FILES_OR_FOLDERS...     (bpy module, from the checkout)

Run with --help for every option; the parameters and defaults are the panel's.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

HERE = Path(__file__).resolve()


def load_package():
    """This checkout as the package ``mocapseg``, so its relative imports work outside Blender's loader."""
    if "mocapseg" in sys.modules:
        return sys.modules["mocapseg"]
    spec = importlib.util.spec_from_file_location(
        "mocapseg", HERE.parent / "__init__.py", submodule_search_locations=[str(HERE.parent)]
    )
    package = importlib.util.module_from_spec(spec)
    sys.modules["mocapseg"] = package
    spec.loader.exec_module(package)
    return package


def script_arguments(argv: list[str]) -> list[str]:
    """Blender passes its own arguments first; ours follow ``--``."""
    return argv[argv.index("--") + 1 :] if "--" in argv else argv[1:]


def main() -> int:
    try:
        import bpy  # noqa: F401
        import scipy  # noqa: F401
    except ImportError as exc:
        print(
            f"mocapseg_batch: {exc.name} is missing. Run inside Blender with the mocapseg extension installed, "
            "or in a Python with the bpy module and scipy (see README).",
            file=sys.stderr,
        )
        return 2
    load_package()
    from mocapseg.mocapseg_addon import batch

    return batch.main(script_arguments(sys.argv), HERE)


if __name__ == "__main__":
    sys.exit(main())
