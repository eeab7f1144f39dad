"""A progress line on stderr for long runs: where the simulation is, how fast, how long left.

A run of a few seconds says nothing until its summary; a longer one rewrites one line on a
terminal (never on a pipe or a file, where `\\r` would be noise in a log) until it ends, and
then clears it, so that what follows starts on a clean line.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO

DELAY = 2.0  # [s] of wall time before the line appears: short runs stay silent
INTERVAL = 0.25  # [s] of wall time between two updates


class Progress:
    """Call with the simulated time reached; `close` clears the line. `force` shows it even
    when the stream is not a terminal, from the first update."""

    def __init__(self, total: float, stream: TextIO | None = None, *, force: bool = False,
                 clock=time.monotonic) -> None:
        self.total = total
        self.stream = stream if stream is not None else sys.stderr
        isatty = getattr(self.stream, "isatty", None)
        self.enabled = force or bool(isatty and isatty())
        self.delay = 0.0 if force else DELAY
        self._clock = clock
        self._start = clock()
        self._last = -INTERVAL
        self._shown = False
        self._width = 0

    def __call__(self, t: float) -> None:
        if not self.enabled:
            return
        wall = self._clock() - self._start
        if wall < self.delay or (wall - self._last < INTERVAL and t < self.total):
            return
        self._last = wall
        share = t / self.total if self.total > 0 else 1.0
        speed = t / wall if wall > 0 else 0.0
        left = (self.total - t) / speed if speed > 0 else 0.0
        text = (f"nudge sim: {t:.0f} of {self.total:g} s simulated ({100 * share:.0f} %), "
                f"{speed:.1f}x real time, about {left:.0f} s left")
        self._width = max(self._width, len(text))
        self.stream.write("\r" + text.ljust(self._width))
        self.stream.flush()
        self._shown = True

    def close(self) -> None:
        if self._shown:
            self.stream.write("\r" + " " * self._width + "\r")
            self.stream.flush()
            self._shown = False
