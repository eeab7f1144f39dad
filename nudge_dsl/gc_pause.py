"""Pausing Python's cyclic garbage collector while a program is built.

Why: loading a large network builds millions of syntax-tree objects, none of them garbage,
and every full collection walks all of those made so far, again and again: a 2,000-agent
network loaded in 11.6 s with the collector on and 7.2 s with it paused. Reference counting
still frees everything at once; only cycles wait until the collector is back on.
"""

from __future__ import annotations

import gc
from collections.abc import Iterator
from contextlib import contextmanager


@contextmanager
def gc_paused() -> Iterator[None]:
    """No cyclic collection inside; nests, and restores the collector as it was."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()
