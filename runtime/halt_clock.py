"""Path time against run time: how carttraj waits for the arm during a protective stop.

A robot controller that stops protectively keeps its place in the program and carries on
from there. Carttraj does the same with a clock of its own: path time runs with run time
until a halt, stands still during it, and after the release comes back to full rate over
`ramp` seconds (rate r from 0 to 1), so that the reference sets off smoothly instead of
jumping to lap speed: velocity scales by r, acceleration by r^2 plus r' times the velocity.
"""

from __future__ import annotations

RESUME_RAMP = 0.5  # [s] from standing to lap speed after a halt


class HaltClock:
    """`at(t)` gives (path time, rate, d rate/dt). Never halted, it is the identity."""

    def __init__(self, ramp: float = RESUME_RAMP) -> None:
        self.ramp = ramp
        self.halted = False
        self.ever_halted = False
        self._t0 = 0.0  # run time of the last halt or release
        self._tau0 = 0.0  # path time then

    def at(self, t: float) -> tuple[float, float, float]:
        if not self.ever_halted:
            return t, 1.0, 0.0
        if self.halted:
            return self._tau0, 0.0, 0.0
        since = t - self._t0
        if since >= self.ramp:
            return self._tau0 + 0.5 * self.ramp + (since - self.ramp), 1.0, 0.0
        since = max(since, 0.0)
        return self._tau0 + since * since / (2.0 * self.ramp), since / self.ramp, 1.0 / self.ramp

    def tau(self, t: float) -> float:
        """Path time at run time t."""
        return self.at(t)[0]

    def halt(self, t: float) -> None:
        if not self.halted:
            self._tau0, self._t0 = self.tau(t), t
            self.halted = self.ever_halted = True

    def release(self, t: float) -> None:
        if self.halted:
            self._t0 = t  # _tau0 stays: the path time the halt froze
            self.halted = False
