"""A wall-clock driver: the engine at a fixed rate, against the real time of a robot.

Each tick reads one sample (your sensor and your arm's state), steps the engine at the
tick's time, and hands the step to your servo. The ticks are scheduled on absolute times
(start + k / rate), so a late tick does not delay the ones after it; a tick that finds the
next one already due is counted as an overrun, and the driver carries on from the present
rather than running a burst to catch up (a servo wants fresh samples, not old ones).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

from .engine import Engine, Step
from .plane import Vec3


class Sample(NamedTuple):
    """One reading, world frame: tool tip position [m] and velocity [m/s], the external
    force on the tool [N] (None: no reading), the trackball's reading (None: none)."""

    position: Vec3
    velocity: Vec3
    force: Vec3 | None = None
    device: tuple[float, float] | None = None


@dataclass
class DriverStats:
    ticks: int = 0
    overruns: int = 0  # ticks that ended after the next one was due
    worst_late: float = 0.0  # [s] the latest a tick started after its time


class RealTimeDriver:
    """`read()` gives a `Sample`; `write(step)` takes the engine's `Step`. `clock` and
    `sleep` are the wall clock and its wait (time.monotonic and time.sleep), replaceable
    for a simulated clock."""

    def __init__(self, engine: Engine, read: Callable[[], Sample],
                 write: Callable[[Step], None], *, rate: float = 1000.0,
                 clock: Callable[[], float] = time.monotonic,
                 sleep: Callable[[float], None] = time.sleep) -> None:
        if not rate > 0:
            raise ValueError(f"rate must be positive [Hz], got {rate!r}")
        self.engine, self.read, self.write = engine, read, write
        self.period = 1.0 / rate
        self.clock, self.sleep = clock, sleep
        self.stats = DriverStats()

    def run(self, duration: float | None = None,
            stop: Callable[[], bool] | None = None) -> DriverStats:
        """Tick until `duration` [s] of wall time has passed or `stop()` says so; the
        engine's time is the wall time since the start (after the engine's last sample, if
        it has had some: a run may follow another)."""
        start = self.clock()
        offset = max(self.engine.last_t, 0.0)  # a second run goes on from the first's time
        if offset > 0.0:
            offset += self.period
        k = 0
        while True:
            due = start + k * self.period
            now = self.clock()
            if now < due:
                self.sleep(due - now)
                now = self.clock()
            t = offset + k * self.period  # not due - start: the start's rounding creeps in
            if (duration is not None and t - offset > duration) or (stop is not None
                                                                     and stop()):
                return self.stats
            self.stats.worst_late = max(self.stats.worst_late, now - due)
            sample = self.read()
            self.write(self.engine.step(t, position=sample.position, velocity=sample.velocity,
                                        force=sample.force, device=sample.device))
            self.stats.ticks += 1
            k += 1
            elapsed = self.clock() - start
            if elapsed > k * self.period:  # the next tick is already late: skip to the
                self.stats.overruns += 1  # first one still to come
                k = int(elapsed / self.period) + 1
