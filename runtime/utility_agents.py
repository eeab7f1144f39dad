"""The utility agents of the paper's Figure 2: carttraj and the preprocessors as agents.

They wrap the pure classes (`CartTraj`, `ForcePreprocessor`, `TrackballPreprocessor`) so that
their inputs and outputs are blackboard keys: carttraj reads the agreed shape and the change
requests and publishes the reference and the path; preprocessing reads the wrench (or the
trackball), the end effector's state and the path, and publishes impulses; it checks every
reading first (`SensorHealth`) and detects nothing from a faulty one.
"""

from __future__ import annotations

import math

import numpy as np

from . import keys
from .blackboard import Blackboard
from .carttraj import CartTraj
from .features import in_si
from .preprocessing import ForcePreprocessor
from .records import ChangeRequests, ImpulseRecord
from .sensor_health import FaultChange, SensorHealth, SensorSpec

TRACKBALL = "trackball"  # raw trackball / 6-DOF mouse reading, for pretb
# [N] a push too short to be a nudge is logged as a `blow` when its peak is above this: a
# knock on the tool is worth knowing about, sensor noise (tenths of a newton) is not
BLOW_FORCE = 10.0


class CartTrajAgent:
    """Turns the agreed shape and parameters into the reference path (paper, section 4.3)."""

    name = "carttraj"

    def __init__(self, traj: CartTraj, board: Blackboard, *, period: float = 1e-2,
                 phase: float = 0.0, bounds: dict[str, tuple[float, float]] | None = None):
        """bounds: per parameter, the range the rule files declare (carttraj has its own too)."""
        self.traj = traj
        self.bounds = bounds or {}
        self.period = period
        self.phase = phase
        self.client = board.client(
            self.name, reads=[keys.SHAPE, keys.REQUEST + "*", keys.HALT],
            writes=[keys.REFERENCE, keys.PATH, keys.USES, keys.PARAM + "*"])
        self._seen: dict[str, int] = {}
        self._publish_path()

    def _publish_path(self) -> None:
        self.client.set(keys.PATH, self.traj.path)
        self.client.set(keys.USES, self.traj.uses)
        for name, value in self.traj.params.items():
            self.client.set(keys.param(name), value)

    def tick(self, t: float) -> None:
        changed = False
        halt = bool(self.client.get(keys.HALT))
        if halt != self.traj.halted:  # the plant stopped protectively, or resumes
            (self.traj.halt if halt else self.traj.release)(t)
        shape = self.client.get(keys.SHAPE)
        if shape is not None and shape != self.traj.family:
            self.traj.set_path(t, family=shape)
            changed = True
        for key in self.client.keys(keys.REQUEST):
            requests: ChangeRequests = self.client.get(key)
            last = self._seen.get(key, 0)
            if not requests.changes or requests.changes[-1].seq == last:
                continue  # seen to the end already (seq grows along `changes`): most ticks
            for change in requests.changes:
                if change.seq > last:
                    changed |= self._apply(t, requests.agent, change)
            if requests.changes:
                self._seen[key] = requests.changes[-1].seq
        if changed:
            self._publish_path()
        self.client.set(keys.REFERENCE, self.traj.reference_floats(t))

    def _apply(self, t: float, agent: str, change) -> bool:
        params = dict(self.traj.params)
        if change.parameter not in params:
            self.client.emit("request_ignored", agent=agent, parameter=change.parameter,
                             reason=f"carttraj has no parameter '{change.parameter}'; it has "
                                    f"{', '.join(params)}")
            return False
        before = params[change.parameter]
        wanted = before + change.delta
        if change.parameter in self.bounds:
            low, high = self.bounds[change.parameter]
            wanted = min(max(wanted, min(low, before)), max(high, before))
        result = self.traj.set_path(t, **{change.parameter: wanted})
        after = result.params[change.parameter]
        if after == before:
            self.client.emit("request_ignored", agent=agent, parameter=change.parameter,
                             reason="already at its bound")
            return False
        self.client.emit("param", name=change.parameter, **{"from": round(before, 6),
                         "to": round(after, 6)}, agent=agent, reflex=change.reflex,
                         clamped=change.parameter in result.clamped)
        return True


class PreprocessingAgent:
    """preft (force/torque sensor) or pretb (trackball): impulses out of a raw stream."""

    def __init__(self, board: Blackboard, preprocessor: ForcePreprocessor | None = None, *,
                 source_key: str = keys.WRENCH, name: str = "preft", period: float = 2e-3,
                 phase: float = 0.0, sensor: SensorSpec | None = None):
        """sensor: what the plant declares of the sensor behind `source_key` (its rated
        range, sample period and noise), for the health check; default `SensorSpec()`."""
        self.name = name
        self.period = period
        self.phase = phase
        self.pre = preprocessor or ForcePreprocessor()
        self.source_key = source_key
        self.client = board.client(
            name, reads=[source_key, keys.EE_POSITION, keys.EE_VELOCITY, keys.PATH, keys.HALT],
            writes=[keys.IMPULSE])
        self.count = 0
        self.health = SensorHealth(sensor)
        self._halted_at = -math.inf  # [s] the latest tick the plant was in a protective stop

    @property
    def sensor(self) -> SensorSpec:
        return self.health.sensor

    @sensor.setter
    def sensor(self, spec: SensorSpec) -> None:
        """The plant declares its sensor (before the run: the check starts afresh)."""
        self.health = SensorHealth(spec)

    def tick(self, t: float) -> None:
        client, health = self.client, self.health  # locals: this runs at the sensor's rate
        entry = client.entry(self.source_key)
        if entry is None:
            return  # a sensor that never published: nothing to detect, nothing to check
        if client.get(keys.HALT):  # the plant's protective stop, faults or not
            self._halted_at = t
        for change in health.update(t, entry.value, entry.t):
            self._log(change)
        if health.fault is not None:
            return  # no impulse from a faulty reading
        reading = entry.value
        position = client.get(keys.EE_POSITION)
        path = client.get(keys.PATH)
        if position is None or path is None:
            return
        velocity = client.get(keys.EE_VELOCITY)
        impulse = self.pre.update(t, reading, position,
                                  velocity if velocity is not None else np.zeros(2), path)
        if impulse is None:
            if self.pre.detector.short is not None:  # rare: a push too short to be a nudge
                short = self.pre.detector.take_short()
                if short.peak >= BLOW_FORCE:
                    self._blow(short.t_start, short.t_end, short.point, short.peak,
                               "too short")
            return
        if self._halted_at >= impulse.t_start:  # the arm stopped protectively: no nudge
            self._blow(impulse.t_start, impulse.t_end, impulse.point, impulse.peak,
                       "protective stop")
            return
        if impulse.truncated:  # longer than a nudge: a hand resting on the tool, or leaning
            self.client.emit("lean", t=round(impulse.t_end, 6),
                             t_start=round(impulse.t_start, 6),
                             point=[round(v, 6) for v in impulse.point],
                             magnitude=round(impulse.magnitude, 4))
            return
        self.count += 1
        record = ImpulseRecord(self.count, impulse.t_start, impulse.t_end, impulse.point,
                               impulse.mean_force, impulse.magnitude, impulse.duration,
                               in_si(impulse.features, self.pre.angle_features))
        self.client.set(keys.IMPULSE, record)
        self.client.emit("impulse", t=round(record.t_end, 6), index=record.index,
                         t_start=round(record.t_start, 6),
                         point=[round(v, 6) for v in record.point],
                         force=[round(v, 4) for v in record.force],
                         magnitude=round(record.magnitude, 4),
                         duration=round(record.duration, 4),
                         features={k: (round(v, 6) if isinstance(v, float) else v)
                                   for k, v in record.features.items()})

    def _blow(self, t_start: float, t_end: float, point, peak: float, reason: str) -> None:
        """A push that is no nudge but worth a line in the log: too short, or so hard that
        the arm stopped protectively (then it is never read as a gesture)."""
        self.client.emit("blow", t=round(t_end, 6), t_start=round(t_start, 6),
                         point=[round(float(v), 6) for v in point], peak=round(peak, 3),
                         reason=reason)

    def finish(self, t: float) -> None:
        """The run ends at t [s]: a fault still under way is logged as ended there."""
        change = self.health.close(t)
        if change is not None:
            self._log(change)

    def _log(self, change: FaultChange) -> None:
        """One `sensor_fault` event; a fault that starts drops the impulse in progress."""
        fields = {"t": round(change.t, 6), "fault": change.fault, "state": change.state,
                  "t_start": round(change.t_start, 6), "sensor": self.source_key}
        if change.state == "start":
            fields["discarded"] = self.pre.discard()
        else:
            fields.update(duration=round(change.duration, 6), reason=change.reason)
        self.client.emit("sensor_fault", **fields)
