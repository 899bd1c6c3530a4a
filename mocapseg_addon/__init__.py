"""Blender layer of mocapseg: operators, panel and settings over :mod:`core`."""

from __future__ import annotations

from . import live, operators, panels, properties

_modules = (live, properties, operators, panels)


def register() -> None:
    for module in _modules:
        module.register()


def unregister() -> None:
    for module in reversed(_modules):
        module.unregister()
