"""Blender layer of mocapseg: operators, panel and settings over :mod:`core`."""

from __future__ import annotations

from . import operators, panels, properties

_modules = (properties, operators, panels)


def register() -> None:
    for module in _modules:
        module.register()


def unregister() -> None:
    for module in reversed(_modules):
        module.unregister()
