"""Work done in steps: a generator that yields ``(done, total)`` and returns its result.

Detect and Split are written this way so the panel can run them a few steps
per timer tick with Esc between steps (:class:`.operators.Stepped`), and
scripts can run them at once with :func:`drain`.
"""

from __future__ import annotations

from collections.abc import Callable, Generator
from typing import TypeVar

T = TypeVar("T")


def drain(steps: Generator[tuple[int, int], None, T], progress: Callable[[int, int], None] | None = None) -> T:
    """Run ``steps`` to its end and return its result; ``progress(done, total)`` follows each step."""
    while True:
        try:
            done, total = next(steps)
        except StopIteration as finished:
            return finished.value
        if progress:
            progress(done, total)
