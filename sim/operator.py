"""The scripted operator: turns a script's impulses into a force on the tool over time.

It lives on the physics side: it sees where the end effector really is (to fire `near`
impulses as it passes), and its force goes into the plant, never onto the blackboard, so
preprocessing has to find the impulses in the sensor signal like it would with a person.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .script import Impulse


def profile_value(kind: str, u: float) -> float:
    """Shape of an impulse at u in [0, 1] of its duration, peak 1."""
    if not 0.0 <= u <= 1.0:
        return 0.0
    if kind == "half_sine":
        return math.sin(math.pi * u)
    if kind == "triangle":
        return 1.0 - abs(2.0 * u - 1.0)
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
        self.fired: list[tuple[int, float]] = []  # (impulse number, start time)

    def force(self, t: float, position: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        """The operator's force at time t [N], given the tool's state in path coordinates."""
        total = np.zeros(2)
        for item in self.pending:
            if item.start is None:
                self._maybe_trigger(item, t, position, velocity)
            if item.start is not None and item.start <= t:
                u = (t - item.start) / item.spec.duration
                total += profile_value(item.spec.profile, u) * np.asarray(item.spec.force)
        return total

    def _maybe_trigger(self, item: _Pending, t: float, p: np.ndarray, v: np.ndarray) -> None:
        """Start so that the impulse is centred on the closest approach, as a person would."""
        spec = item.spec
        if spec.after is not None and t < spec.after:
            return
        speed2 = float(v @ v)
        offset = p - np.asarray(spec.near)
        if speed2 < 1e-8:
            if math.hypot(*offset) <= spec.within:
                self._start(item, t)
            return
        to_closest = -float(offset @ v) / speed2  # [s] until the straight-line closest point
        if to_closest < 0.0:
            return  # moving away: this pass is over (or began before `after`); wait for the next
        miss = math.hypot(*(offset + v * to_closest))
        if miss <= spec.within and to_closest <= spec.duration / 2.0:
            self._start(item, t)

    def _start(self, item: _Pending, t: float) -> None:
        item.start = t
        self.fired.append((item.number, t))

    def unfired(self) -> list[int]:
        return [item.number for item in self.pending if item.start is None]
