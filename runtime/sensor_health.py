"""Is the sensor reading usable? NaN, inf, saturated, stuck and dropped-out readings, found.

Preprocessing must never read a broken sensor as a nudge: a NaN silences the threshold test
without a word, a frozen reading looks like a push held still, and an inf is no number JSON
can carry. `SensorHealth.update` is fed every reading preprocessing takes, with the time the
sensor wrote it (the blackboard entry's `t`), and says which fault, if any, the reading
shows now; the agent layer stops detecting while one lasts and logs its start and end.

What the check needs to know of the sensor is what its maker would state, so the plant (the
backend, or a real robot's driver) declares it in a `SensorSpec`: the rated range, the
sample period and the noise. Nothing here knows a physics engine or a shape.

Faults, by priority (one is reported at a time; thresholds and why: docs/preprocessing.md):

- `dropout`: no fresh sample for more than `dropout_periods` (5) sample periods;
- `nan`, `inf`: a component NaN, or +-inf;
- `saturated`: a component at or beyond the rated range (abs >= `range`);
- `stuck`: on a noisy sensor, a component exactly equal, bit for bit, for more than
  `stuck_time` (20 ms): noise never repeats itself, a frozen sensor does.

Both times are shorter than the impulse detector's `hold_time` (50 ms): a reading gone stale
or frozen low in the middle of a push is caught before it could end the push as an impulse.
A noiseless sensor (the kinematic plant with `noise: 0`, whose idle reading is exactly zero and
whose square push is exactly flat) legitimately repeats itself: there a frozen reading cannot
be told from a steady force, and `stuck` is not looked for.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

__all__ = ["FAULT_KINDS", "FaultChange", "SensorHealth", "SensorSpec"]

FAULT_KINDS = ("dropout", "nan", "inf", "saturated", "stuck")  # by priority
RATED_RANGE = 130.0  # [N] per component: an ATI Gamma SI-130-10's Fx, Fy rating
SAMPLE_PERIOD = 0.002  # [s] preprocessing's own rate, 500 Hz
STUCK_TIME = 0.02  # [s] see the table above
DROPOUT_PERIODS = 5.0  # [sample periods] see the table above


@dataclass(frozen=True, slots=True)
class SensorSpec:
    """What the sensor's maker states, in the reading's own units (N for a wrist sensor)."""

    range: float = RATED_RANGE  # rated full scale per component
    period: float = SAMPLE_PERIOD  # [s] between two fresh samples
    noise: float = 0.0  # standard deviation of its noise per component; 0: noiseless

    def __post_init__(self) -> None:
        if not (self.range > 0 and self.period > 0 and self.noise >= 0):  # NaN fails too
            raise ValueError(f"need range > 0, period > 0 and noise >= 0, got {self}")


@dataclass(frozen=True, slots=True)
class FaultChange:
    """A fault began (`state` "start") or ended ("end"); times [s] as the readings show."""

    fault: str  # one of FAULT_KINDS
    state: str  # "start" or "end"
    t: float  # start: when it was recognised; end: when the reading was good again
    t_start: float  # when the fault began: its first sample (dropout: the last fresh one)
    reason: str | None = None  # end only: "recovered", another fault's kind, "run end"

    @property
    def duration(self) -> float:
        return self.t - self.t_start


class SensorHealth:
    """The fault a sensor's readings show now, and when each one begins and ends."""

    def __init__(self, sensor: SensorSpec | None = None, *, stuck_time: float = STUCK_TIME,
                 dropout_periods: float = DROPOUT_PERIODS) -> None:
        self.sensor = sensor if sensor is not None else SensorSpec()
        self.stuck_time = stuck_time  # [s]
        self.dropout_after = dropout_periods * self.sensor.period  # [s]
        self.noisy = self.sensor.noise > 0.0  # only then can a repeat mean a frozen sensor
        self.fault: str | None = None  # the fault now, None while the readings are good
        self.since = 0.0  # [s] when it began (FaultChange.t_start)
        self._written: float | None = None  # write time of the last sample classified
        self._last: list[float] = []  # per component, its last value ...
        self._same_since: list[float] = []  # ... and the write time it first had it

    def update(self, t: float, reading: Sequence[float], written: float
               ) -> tuple[FaultChange, ...]:
        """Check the reading preprocessing took at t [s], written by the sensor at `written`
        [s]; returns the faults that ended and began with it (usually none)."""
        if t - written > self.dropout_after:
            kind, since = "dropout", written
        elif written == self._written:
            return ()  # the sample already classified: nothing new
        else:
            self._written = written
            kind, since = self._classify(reading, written)
        if kind == self.fault:
            return ()
        changes = []
        if self.fault is not None:  # a dropout ends when a sample comes; others with the sample
            end = written if self.fault == "dropout" or kind != "dropout" else t
            changes.append(FaultChange(self.fault, "end", end, self.since, kind or "recovered"))
        self.fault, self.since = kind, since
        if kind is not None:
            changes.append(FaultChange(kind, "start", t, since))
        return tuple(changes)

    def close(self, t: float) -> FaultChange | None:
        """The run ends at t [s]: the fault still under way, ended for the log, if any."""
        if self.fault is None:
            return None
        change = FaultChange(self.fault, "end", t, self.since, "run end")
        self.fault = None
        return change

    def _classify(self, reading: Sequence[float], written: float) -> tuple[str | None, float]:
        """The fault a fresh sample shows and when it began; tracks repeats for `stuck`.
        Run on every reading (500 Hz): a good component costs one chained comparison,
        which NaN, an infinity and a saturated value all fail."""
        n = len(reading)
        if n != len(self._last):
            self._last, self._same_since = [math.nan] * n, [written] * n
        last, same_since = self._last, self._same_since
        nan = inf = saturated = False
        stuck_since = math.inf
        limit = self.sensor.range
        for i, v in enumerate(reading):
            v = float(v)
            if not -limit < v < limit:
                if v != v:
                    nan = True
                elif v in (math.inf, -math.inf):
                    inf = True
                else:
                    saturated = True
            if v != last[i]:  # NaN never equals: a NaN is never "stuck"
                last[i], same_since[i] = v, written
            elif written - same_since[i] > self.stuck_time:
                stuck_since = min(stuck_since, same_since[i])
        if nan or inf or saturated:  # by priority; `update` keeps `since` while it lasts
            return "nan" if nan else "inf" if inf else "saturated", written
        if self.noisy and stuck_since < math.inf:
            return "stuck", stuck_since
        return None, written
