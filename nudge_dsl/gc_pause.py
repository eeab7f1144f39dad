"""Pausing Python's cyclic garbage collector while a program is built.

Why: loading a large network builds millions of syntax-tree objects, none of them garbage,
and every full collection walks all of those made so far, again and again: a 2,000-agent
network loaded in 11.6 s with the collector on and 7.2 s with it paused. Reference counting
still frees everything at once; only cycles wait until the collector is back on.

Turning the collector back on is not free either: everything made while it was off is in
its youngest generation, so the next collections walk all of it, once per generation as it
is promoted (0.3 s each at 1,000 agents). A pause asked to (`freeze_large`, a run's load)
that built more than `FREEZE_ABOVE` tracked objects therefore freezes them (`gc.freeze`):
they are a program's trees, kept for as long as the program, with no reference cycle among
them (tested), so still freed by reference counting when it goes. The price is that a cycle
that was already garbage then is never collected, which is why a check (`nudge check`, an
editor's server checking at every change) never freezes; below the bound (the shipped rules
build a few thousand objects) nothing is frozen. A second large load in one process first
collects the cycles left since the last, so that a tuning study's trials leak nothing.
"""

from __future__ import annotations

import gc
from collections.abc import Iterator
from contextlib import contextmanager

FREEZE_ABOVE = 100_000  # tracked objects built in one pause


@contextmanager
def gc_paused(*, freeze_large: bool = False) -> Iterator[None]:
    """No cyclic collection inside; nests, and restores the collector as it was (so only the
    outermost pause may freeze)."""
    enabled = gc.isenabled()
    if freeze_large and enabled and gc.get_freeze_count():
        # a later large load in the same process (a tuning study's next trial): collect
        # what the last one left as cyclic garbage (its compiled network) before it could
        # be frozen; the frozen trees are not walked, so this costs little
        gc.collect()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            if freeze_large and gc.get_count()[0] > FREEZE_ABOVE:
                gc.freeze()
            gc.enable()
