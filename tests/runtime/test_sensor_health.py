"""The sensor-health check: NaN, inf, saturated, stuck and dropped-out readings are found,
each started and ended once, and the preprocessing agent detects nothing from them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nudge.runtime import keys
from nudge.runtime.blackboard import Blackboard
from nudge.runtime.paths import Path, PathParams
from nudge.runtime.sensor_health import FaultChange, SensorHealth, SensorSpec
from nudge.runtime.utility_agents import PreprocessingAgent

PERIOD = 0.002  # [s] 500 Hz
NOISY = SensorSpec(range=130.0, period=PERIOD, noise=0.3)
QUIET = SensorSpec(range=130.0, period=PERIOD, noise=0.0)
RECT = Path.from_family("rectangle", PathParams(width=0.30, height=0.20, thickness=0.06))


def feed(health: SensorHealth, reading, *, t0: float = 0.0, t1: float = 1.0,
         fresh=lambda t: True) -> list[FaultChange]:
    """500 Hz samples of reading(t); `fresh(t)` False: the sensor publishes nothing then."""
    changes, written, value = [], None, None
    for k in range(round(t0 / PERIOD), round(t1 / PERIOD)):
        t = k * PERIOD
        if fresh(t) or written is None:
            written, value = t, reading(t)
        changes += health.update(t, value, written)
    return changes


def noisy(seed: int = 0):
    rng = np.random.default_rng(seed)
    return lambda t: tuple(rng.normal(0.0, 0.3, 2).tolist())


def faulty(base, bad, start: float = 0.3, end: float = 0.5):
    return lambda t: bad(t, base(t)) if start <= t < end - 1e-9 else base(t)


@pytest.mark.parametrize(("kind", "bad"), [
    ("nan", lambda t, v: (math.nan, v[1])),
    ("inf", lambda t, v: (v[0], -math.inf)),
    ("saturated", lambda t, v: (130.0, v[1])),
    ("saturated", lambda t, v: (v[0], -200.0)),
    ("stuck", lambda t, v: (0.123456, v[1])),
])
def test_a_fault_starts_once_and_ends_once_with_its_duration(kind, bad):
    changes = feed(SensorHealth(NOISY), faulty(noisy(), bad))
    assert [(c.fault, c.state) for c in changes] == [(kind, "start"), (kind, "end")]
    start, end = changes
    assert start.t_start == pytest.approx(0.3)
    assert 0.3 <= start.t <= 0.3 + (0.021 if kind == "stuck" else 0.0)  # stuck: after 20 ms
    assert (end.t, end.reason) == (pytest.approx(0.5), "recovered")
    assert end.duration == pytest.approx(0.2)


def test_a_dropout_starts_after_five_missed_samples_and_ends_with_the_next_sample():
    health = SensorHealth(NOISY)
    changes = feed(health, noisy(), fresh=lambda t: not 0.3 < t < 0.5 - 1e-9)
    assert [(c.fault, c.state) for c in changes] == [("dropout", "start"), ("dropout", "end")]
    start, end = changes
    assert start.t_start == pytest.approx(0.3)  # the last fresh sample
    assert 0.3 + 5 * PERIOD - 1e-9 <= start.t <= 0.3 + 6 * PERIOD + 1e-9
    assert end.t == pytest.approx(0.5) and end.duration == pytest.approx(0.2)


def test_a_sample_read_twice_is_no_dropout_and_no_stuck_reading():
    """Preprocessing may read faster than the sensor writes: the same entry twice is fine."""
    health = SensorHealth(SensorSpec(period=0.004, noise=0.3))
    assert feed(health, noisy(), fresh=lambda t: round(t / PERIOD) % 2 == 0) == []


def test_a_noiseless_sensor_may_repeat_itself_a_noisy_one_may_not():
    """Exactly zero at rest, exactly flat on a square push: legitimate on a noiseless sensor
    (the kinematic plant without noise), a frozen sensor on a noisy one."""
    steady = lambda t: (0.0, 0.0) if t < 0.5 else (15.0, 0.0)  # noqa: E731
    assert feed(SensorHealth(QUIET), steady) == []
    health = SensorHealth(NOISY)
    changes = feed(health, steady)  # fz stays exactly 0 throughout: stuck, and stays so
    assert [(c.fault, c.state, c.t_start) for c in changes] == [("stuck", "start", 0.0)]
    assert 0.02 < changes[0].t <= 0.022 + 1e-9 and health.fault == "stuck"


def test_one_fault_at_a_time_by_priority_and_a_change_of_fault_is_logged_as_such():
    def reading(t):
        if 0.2 <= t < 0.4:
            return (math.nan, 200.0)  # NaN and saturated: NaN wins
        return (0.0 + t, 1.0 - t)

    health = SensorHealth(NOISY)
    changes = feed(health, reading, t1=0.3)
    changes += feed(health, reading, t0=0.3, t1=0.6, fresh=lambda t: t < 0.35 or t >= 0.45)
    assert [(c.fault, c.state, c.reason) for c in changes] == [
        ("nan", "start", None), ("nan", "end", "dropout"), ("dropout", "start", None),
        ("dropout", "end", "recovered")]


def test_a_fault_still_under_way_is_closed_at_the_runs_end():
    health = SensorHealth(NOISY)
    feed(health, lambda t: (math.inf, 0.0))
    change = health.close(1.0)
    assert (change.fault, change.state, change.reason, change.t_start) == ("inf", "end",
                                                                           "run end", 0.0)
    assert health.fault is None and health.close(1.0) is None


@pytest.mark.parametrize("spec", [dict(range=0.0), dict(period=-1.0), dict(noise=math.nan)])
def test_a_sensor_cannot_be_declared_without_a_range_a_period_and_a_noise(spec):
    with pytest.raises(ValueError):
        SensorSpec(**spec)


class Plant:
    """A 500 Hz wrist sensor on a board, with a half-sine push and an optional fault."""

    def __init__(self, pushes: list[tuple[float, float]], fault=None):
        self.now = 0.0
        self.board = Blackboard(clock=lambda: self.now, on_event=self.log)
        self.events: list[dict] = []
        self.agent = PreprocessingAgent(self.board, sensor=NOISY)
        self.client = self.board.client("plant", writes=[keys.WRENCH, keys.EE_POSITION,
                                                         keys.EE_VELOCITY, keys.PATH])
        self.client.set(keys.PATH, RECT)
        self.pushes, self.fault = pushes, fault
        self.rng = np.random.default_rng(3)

    def log(self, kind: str, fields: dict) -> None:
        self.events.append({"kind": kind, **fields})

    def run(self, seconds: float) -> None:
        for k in range(round(seconds / PERIOD)):
            self.now = t = k * PERIOD
            fz = sum(15.0 * math.sin(math.pi * (t - t0) / d) for t0, d in self.pushes
                     if t0 < t < t0 + d)
            reading = (float(self.rng.normal(0.0, 0.3)), fz + float(self.rng.normal(0.0, 0.3)))
            if self.fault is not None:
                reading = self.fault(t, reading)
            self.client.set(keys.EE_POSITION, (0.15, 0.0))
            self.client.set(keys.EE_VELOCITY, (0.0, 0.1))
            if reading is not None:
                self.client.set(keys.WRENCH, reading)
            self.now = t + 0.001  # preprocessing ticks between two samples
            self.agent.tick(self.now)
        self.agent.finish(self.now)

    def of_kind(self, kind: str) -> list[dict]:
        return [e for e in self.events if e["kind"] == kind]


@pytest.mark.parametrize("kind", ["nan", "stuck", "dropout"])
def test_a_fault_during_a_push_discards_it_and_the_next_push_is_detected(kind):
    """The push at 0.5 s lasts 0.6 s; the fault covers its middle. Without the check, a NaN
    would end detection silently and a frozen reading would be read as a push held."""
    frozen = {}

    def fault(t, reading):
        if not 0.6 <= t < 0.9:
            return reading
        if kind == "dropout":
            return None
        return (reading[0], math.nan) if kind == "nan" else frozen.setdefault("v", reading)

    plant = Plant([(0.5, 0.6), (2.0, 0.3)], fault)
    plant.run(3.0)
    faults = plant.of_kind("sensor_fault")
    assert [(e["fault"], e["state"]) for e in faults] == [(kind, "start"), (kind, "end")]
    assert faults[0]["discarded"] is True and faults[0]["sensor"] == keys.WRENCH
    assert faults[1]["duration"] == pytest.approx(0.3, abs=0.013)
    impulses = plant.of_kind("impulse")
    assert [round(e["t_start"], 1) for e in impulses] == [2.0]  # only the later push
    assert plant.of_kind("lean") == []


def test_without_a_fault_both_pushes_are_impulses():
    """The rig itself detects both pushes: the test above can fail."""
    plant = Plant([(0.5, 0.6), (2.0, 0.3)])
    plant.run(3.0)
    assert [round(e["t_start"], 1) for e in plant.of_kind("impulse")] == [0.5, 2.0]
    assert plant.of_kind("sensor_fault") == []
