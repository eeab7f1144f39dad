"""Injected sensor faults: the reading a sensor publishes, made to lie on purpose, to test.

A script's `faults:` list says when the sensor goes bad and how. The fault is in the reading
only (what goes on the blackboard), never in the physics: the operator still pushes and the
arm still feels it, the sensor just does not say so. Every backend passes its reading
through `SensorFaults.reading` before publishing it (the kinematic plant's and the MuJoCo
arm's wrist sensor, and the trackball), so the same script lies the same way on each.

| kind | the published reading, from `at` for `duration` |
|---|---|
| `nan` | NaN |
| `inf` | +-inf, the sign of the true reading |
| `stuck` | frozen at the value it had at `at` |
| `saturated` | pegged at the rated range, +-`range`, on the side the reading was on at `at` |
| `dropout` | nothing is published: the blackboard keeps the last sample, growing old |

`axis: x` or `axis: z` limits the fault to one component (one broken gauge); a dropout loses
the whole sample. There is no randomness here: the same script gives the same bytes.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from nudge.runtime.sensor_health import SensorSpec

# The simulated wrist sensor's rating, per in-plane component [N]: an ATI Delta SI-660-60's
# Fx and Fy. Far above any nudge (the examples' reach 25 N), and above the arm's protective
# stop (150 N, sim/protective.py), which has to sense a hard push to stop for it.
WRIST_RANGE = 660.0
MIN_DURATION = 0.01  # [s] five samples at 500 Hz: a shorter dropout is no more than jitter
AXES = {"x": (0,), "z": (1,), None: None}  # None: every component

_Real = Annotated[float, Field(strict=True, allow_inf_nan=False)]  # as sessions/script.py's


class Fault(BaseModel):
    """One injected fault: from `at` for `duration` the sensor's reading is `kind`."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    at: _Real = Field(ge=0, description="[s] when the reading goes bad")
    duration: _Real = Field(ge=MIN_DURATION, le=3600, description="[s] how long it stays bad")
    kind: Literal["nan", "inf", "stuck", "saturated", "dropout"]
    axis: Literal["x", "z"] | None = Field(None, description="one component (default: all)")

    @model_validator(mode="after")
    def _whole_sample(self) -> Fault:
        if self.kind == "dropout" and self.axis is not None:
            raise ValueError("'axis' does not go with a dropout: the whole sample is lost")
        return self


class _Active:
    """A fault's window and, once it has begun, what it froze (the value, or the rail)."""

    def __init__(self, fault: Fault) -> None:
        self.fault = fault
        self.start, self.end = fault.at, fault.at + fault.duration
        self.axes = AXES[fault.axis]
        self.held: list[float] | None = None  # the reading at `at`: stuck and saturated

    def apply(self, values: list[float], spec: SensorSpec) -> None:
        """Lie about `values` in place (a dropout is the caller's: nothing is published)."""
        if self.held is None:
            self.held = list(values)
        kind = self.fault.kind
        for i in self.axes if self.axes is not None else range(len(values)):
            if kind == "nan":
                values[i] = math.nan
            elif kind == "inf":
                values[i] = math.copysign(math.inf, values[i])
            elif kind == "stuck":
                values[i] = self.held[i]
            elif kind == "saturated":
                values[i] = math.copysign(spec.range, self.held[i])


class SensorFaults:
    """A script's faults, applied to one sensor's readings in time order."""

    def __init__(self, faults: Sequence[Fault], spec: SensorSpec) -> None:
        """spec: the sensor's own declaration (its rated range is where it saturates)."""
        self.spec = spec
        self._faults = [_Active(f) for f in sorted(faults, key=lambda f: f.at)]

    def __bool__(self) -> bool:
        return bool(self._faults)

    def reading(self, t: float, value: Sequence[float]):
        """The reading to publish at t [s]: `value` itself while no fault is under way, a
        lying copy (a tuple of floats) while one is, None during a dropout."""
        under_way = [f for f in self._faults if f.start <= t < f.end]
        if not under_way:
            return value
        values = [float(v) for v in value]
        for f in under_way:
            if f.fault.kind == "dropout":
                return None
            f.apply(values, self.spec)
        return tuple(values)
