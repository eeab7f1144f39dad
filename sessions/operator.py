"""The scripted operator: turns a script's impulses into a force on the tool over time.

It lives on the physics side: it sees where the end effector really is (to fire `near`
impulses as it passes), and its force goes into the plant, never onto the blackboard, so
preprocessing has to find the impulses in the sensor signal like it would with a person.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .script import HOLD_RAMP, Impulse


def profile_value(kind: str, u: float, duration: float = 1.0) -> float:
    """Shape of an impulse at u in [0, 1] of its `duration` [s], peak 1."""
    if not 0.0 <= u <= 1.0:
        return 0.0
    if kind == "hold":  # steady, with smooth ends of HOLD_RAMP seconds
        edge = min(u, 1.0 - u) * duration / HOLD_RAMP
        return 1.0 if edge >= 1.0 else 0.5 * (1.0 - math.cos(math.pi * edge))
    if kind == "half_sine":
        return math.sin(math.pi * u)
    if kind == "triangle":
        return 1.0 - abs(2.0 * u - 1.0)
    if kind == "ramp":  # a steady build-up and a quick release
        return u / 0.8 if u < 0.8 else (1.0 - u) / 0.2
    return 1.0


@dataclass
class _Pending:
    number: int
    spec: Impulse
    start: float | None = None
    best: float = math.inf  # closest predicted miss distance seen [m]


class ScriptedOperator:
    def __init__(self, impulses: tuple[Impulse, ...]):
        self.pending = [_Pending(i + 1, spec, spec.at) for i, spec in enumerate(impulses)]
        # Timed impulses wait in start order and join `waiting` when their time comes, so a
        # step costs the impulses under way or watching for their point, not all of them.
        self._timed = sorted((p for p in self.pending if p.start is not None),
                             key=lambda p: (p.start, p.number))
        self._next_timed = 0
        self.waiting = [p for p in self.pending if p.start is None]  # near: watching
        self.fired: list[tuple[int, float]] = []  # (impulse number, start time)
        self._quiet_until = -math.inf  # [s] before this, surely no force and no trigger

    def force_xz(self, t: float, px: float, pz: float, vx: float, vz: float
                 ) -> tuple[float, float]:
        """The operator's force at time t [N], given the tool's state in path coordinates,
        in plain floats, for the 1 kHz plants (a `nudge.sim.hand.Hand`). Impulses that have
        ended are dropped, so the cost is that of the impulses still to come or under way;
        and while none is under way and none can start (see `_quiet`), a call is one
        comparison."""
        if t < self._quiet_until:
            return 0.0, 0.0
        fx = fz = 0.0
        done = False
        timed = self._timed
        while self._next_timed < len(timed) and timed[self._next_timed].start <= t:
            self.waiting.append(timed[self._next_timed])
            self._next_timed += 1
        for item in self.waiting:
            if item.start is None:
                self._maybe_trigger(item, t, px, pz, vx, vz)
                if item.start is None:
                    continue
            if item.start > t:
                continue
            u = (t - item.start) / item.spec.duration
            if u > 1.0:
                done = True
                continue
            scale = profile_value(item.spec.profile, u, item.spec.duration)
            fx += scale * item.spec.force[0]
            fz += scale * item.spec.force[1]
        if done:
            self.waiting = [item for item in self.waiting if item.start is None
                            or (t - item.start) <= item.spec.duration]
        self._quiet_until = self._quiet()
        return fx, fz

    def _quiet(self) -> float:
        """[s] the time before which `force_xz` would add nothing and start nothing: the next
        timed impulse's start, and each watching impulse's `after` (one with no `after`, or
        one under way, can act at any step: then -inf)."""
        quiet = self._timed[self._next_timed].start if self._next_timed < len(self._timed) \
            else math.inf
        for item in self.waiting:
            if item.start is not None or item.spec.after is None:
                return -math.inf
            quiet = min(quiet, item.spec.after)
        return quiet

    def applied(self, t: float) -> tuple[float, float]:
        """The force the fired impulses gave at time t [N], at any time after the fact (for
        checking what a sensor measured against what was applied)."""
        fx = fz = 0.0
        for item in self.pending:
            if item.start is not None:
                scale = profile_value(item.spec.profile, (t - item.start) / item.spec.duration,
                                      item.spec.duration)
                fx += scale * item.spec.force[0]
                fz += scale * item.spec.force[1]
        return fx, fz

    def _maybe_trigger(self, item: _Pending, t: float, px: float, pz: float, vx: float,
                       vz: float) -> None:
        """Start so that the impulse is centred on the closest approach, as a person would."""
        spec = item.spec
        if spec.after is not None and t < spec.after:
            return
        ox, oz = px - spec.near[0], pz - spec.near[1]
        speed2 = vx * vx + vz * vz
        if speed2 < 1e-8:
            if math.hypot(ox, oz) <= spec.within:
                self._start(item, t)
            return
        to_closest = -(ox * vx + oz * vz) / speed2  # [s] until the straight-line closest point
        if to_closest < 0.0:
            return  # moving away: this pass is over (or began before `after`); wait for the next
        miss = math.hypot(ox + vx * to_closest, oz + vz * to_closest)
        if miss <= spec.within and to_closest <= spec.duration / 2.0:
            self._start(item, t)

    def _start(self, item: _Pending, t: float) -> None:
        item.start = t
        self.fired.append((item.number, t))

    def unfired(self) -> list[int]:
        return [item.number for item in self.pending if item.start is None]
