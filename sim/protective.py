"""The protective stop: when the arm stops following its path, and when it may go back.

A collaborative arm (ISO 10218-1, ISO/TS 15066) limits what it does to the person beside it:
it yields within its torque limits, and on a force above a protective limit, a tracking
error too large to be a nudge, or a state that makes no sense, it stops being a path
follower. This is the state machine that decides so, every servo tick:

    running --(force > 150 N | error > 5 cm | non-finite state)--> stopped
    stopped --(force known and below 5 N for 0.25 s, the arm at rest)--> returning
    returning --(the servo is back on the path)--> running        (logged as `resume`)
    returning --(force > 150 N | no valid force reading)--> stopped

A force that is not known (NaN: the sensor faulted or dropped out) is never a reason to
stop a running arm (preprocessing logs the fault, and the path goes on as planned), but it
is never a release either: a stopped arm stays stopped, and an arm on its way back stops
again, since it could not feel the person it might be moving toward.

What the arm does in each mode is the servo's business (sim/mujoco_backend.py): stopped, it
holds compliant where the push leaves it; returning, it goes back to where the stop found
it at a bounded speed. While the supervisor is engaged the plant asks carttraj to halt
(`keys.HALT`): the reference waits, as a robot controller's program pointer does, and sets
off again after the resume. Each stop is one `protective_stop` event (its cause, the force,
the error, where) and each resume one `resume` event (how long it was stopped, the largest
force felt). Nothing here knows a physics engine: forces in newtons, distances in metres.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from enum import Enum

Pair = tuple[float, float]


@dataclass(frozen=True)
class ProtectiveLimits:
    """The protective stop's limits: a nudge is 5 to 40 N and moves the tool millimetres;
    ISO/TS 15066 puts the hand's and arm's transient contact limits at 140 to 160 N."""

    force: float = 150.0  # [N] a sensed external force above this stops the arm
    tracking: float = 0.05  # [m] a tool this far from where the servo wants it stops it
    release_force: float = 5.0  # [N] below this the operator has let go ...
    release_time: float = 0.25  # [s] ... for this long, before the arm moves again
    return_speed: float = 0.25  # [m/s] the fastest the tool moves on the way back


class Mode(Enum):
    RUNNING = "running"
    STOPPED = "stopped"
    RETURNING = "returning"


class ProtectiveStop:
    """The mode, its transitions and their events. `emit(kind, **fields)` logs one (the
    servo agent's blackboard client's `emit`)."""

    def __init__(self, emit: Callable[..., None], limits: ProtectiveLimits | None = None
                 ) -> None:
        self.emit = emit
        self.limits = limits or ProtectiveLimits()
        self.mode = Mode.RUNNING
        self.stopped_at = 0.0  # [s] when the latest began
        self.peak = 0.0  # [N] the largest force felt since then
        self._released_at: float | None = None

    @property
    def released(self) -> bool:
        """Stopped, and the operator has let go (the arm rests where it was left)."""
        return self.mode is Mode.STOPPED and self._released_at is not None

    def cause(self, force: float, error: float) -> str | None:
        """Why a running (or returning) arm must stop now, if it must."""
        if math.isnan(force):  # no valid reading: only an arm on its way back stops for it
            return "sensor fault" if self.mode is Mode.RETURNING else None
        if not (math.isfinite(force) and math.isfinite(error)):
            return "non-finite state"
        if force > self.limits.force:
            return "force"
        if error > self.limits.tracking:
            return "tracking error"
        return None

    def stop(self, t: float, cause: str, *, force: float, error: float, tool: Pair) -> None:
        """Enter the stop (from any mode; the plant calls this on a non-finite state)."""
        if self.mode is not Mode.STOPPED or cause == "non-finite state":
            self.emit("protective_stop", cause=cause,
                      force=round(force, 3) if math.isfinite(force) else None,
                      error=round(error, 6) if math.isfinite(error) else None,
                      point=[round(tool[0], 6), round(tool[1], 6)]
                      if all(math.isfinite(c) for c in tool) else None)
        if self.mode is not Mode.STOPPED:
            self.stopped_at, self.peak = t, 0.0
        self.mode, self._released_at = Mode.STOPPED, None
        self.peak = max(self.peak, force if math.isfinite(force) else 0.0)

    def update(self, t: float, force: float, error: float, tool: Pair, *,
               at_rest: bool = True) -> Mode:
        """The mode for this tick. `force` [N] is the sensed external force's magnitude,
        `error` [m] the tool's distance from where the servo wants it; `at_rest`: whether
        the arm has stopped moving (a blow can leave it coasting after the force is gone)."""
        if self.mode is not Mode.STOPPED:
            cause = self.cause(force, error)
            if cause is not None:
                self.stop(t, cause, force=force, error=error, tool=tool)
            return self.mode
        self.peak = max(self.peak, force if math.isfinite(force) else 0.0)
        if not force < self.limits.release_force:  # still pushed (or not known)
            self._released_at = None
        elif self._released_at is None:
            self._released_at = t
        elif t - self._released_at >= self.limits.release_time and at_rest:
            self.mode = Mode.RETURNING
        return self.mode

    def resumed(self, t: float) -> None:
        """The servo is back on its path: running again."""
        if self.mode is Mode.RETURNING:
            self.mode = Mode.RUNNING
            self.emit("resume", stopped_for=round(t - self.stopped_at, 6),
                      peak_force=round(self.peak, 3))
