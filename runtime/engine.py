"""The engine: the perception network and carttraj, for a robot loop of one's own.

`Engine` is what a real robot's controller embeds (and what `nudge replay` drives from a
recorded log): it holds the network of the rule files and the trajectory generator, takes
timestamped samples (the external force on the tool, the tool's position and velocity, in
the robot's world frame), and gives back the reference to follow, the current shape and
parameters, and what was decided since the last sample. It knows no physics engine and no
robot: the path plane's place in the world is a `PlaneFrame`, and the caller's servo turns
the reference into torques (nudge.sim's operational-space controller is one, for the PUMA).

    engine = Engine(start="rectangle", period=8.0)
    for t, force, position, velocity in samples:          # at 1 kHz, say
        step = engine.step(t, force=force, position=position, velocity=velocity)
        servo.track(step.reference.position, step.reference.velocity)
        for event in step.events: ...                      # shape changes, impulses, faults

The simulator builds its network with the same `start_network`; its plants publish to the
blackboard from inside the scheduler rather than through `step`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from nudge.dsl import load_program
from nudge.dsl.model import Program

from . import keys
from .carttraj import CartTraj
from .network import Network
from .paths import FamilyCatalog
from .plane import DEFAULT_FRAME, PlaneFrame, Vec3
from .preprocessing import TrackballPreprocessor
from .records import event_record
from .reference import reference_at
from .sensor_health import SensorSpec
from .utility_agents import TRACKBALL

SAMPLE_PERIOD = 0.001  # [s] what an embedding is assumed to feed, unless it says otherwise
MAX_PERIOD = 3600.0  # [s] the longest lap


def start_network(program: Program, *, start: str, period: float, params: dict[str, float],
                  seed: int = 0, jitter: float = 0.0,
                  on_event: Callable[[str, dict], None] | None = None, preprocessor=None,
                  input_key: str = keys.WRENCH, loop: str = "fast"
                  ) -> tuple[Network, CartTraj]:
    """The network of `program` on `start` (its parameters given by name, the rule files'
    defaults for the rest) with a lap of `period` seconds: what both an embedding and the
    simulator run. A family, parameter or period the rules cannot take is a ValueError that
    says why; a lap too fast for the speed limit is slowed (`traj.lap.slowed`). `loop`: see
    `network.LOOPS`."""
    catalog = FamilyCatalog(program)
    problems = []
    if start not in catalog.names():
        problems.append(f"unknown family '{start}'; the rules declare: "
                        f"{', '.join(sorted(catalog.names()))}")
    if not (isinstance(period, (int, float)) and math.isfinite(period)
            and 0 < period <= MAX_PERIOD):
        problems.append(f"period {period!r}: a lap takes more than 0 and at most "
                        f"{MAX_PERIOD:g} s")
    for name, value in params.items():
        if name not in catalog.parameters:
            problems.append(f"no parameter '{name}'; the rules declare: "
                            f"{', '.join(sorted(catalog.parameters))}")
            continue
        low, high = catalog.parameters[name].bounds
        if not (isinstance(value, (int, float)) and low <= value <= high):
            problems.append(f"{name} {value!r} is outside the range the rules declare, "
                            f"[{low:g}, {high:g}] (SI units)")
    if problems:
        raise ValueError("; ".join(problems))
    traj = CartTraj(start, catalog=catalog, period=period, **params)
    network = Network(program, start_shape=start, traj=traj, jitter=jitter, seed=seed,
                      on_event=on_event, preprocessor=preprocessor, input_key=input_key,
                      loop=loop)
    return network, traj


@dataclass(frozen=True)
class Reference:
    """Where the tool should be, world frame: position [m], velocity [m/s], acceleration
    [m/s^2]."""

    position: Vec3
    velocity: Vec3
    acceleration: Vec3


@dataclass(frozen=True)
class Step:
    """What the engine says after one sample."""

    t: float  # [s] the sample's time
    reference: Reference
    shape: str  # the family carttraj draws
    params: dict[str, float]  # its parameters [SI]
    events: tuple[dict, ...]  # logged since the previous step: {"t", "kind", ...}, as events.jsonl


class Engine:
    """The network and carttraj on the caller's clock. `rules`: a folder or rule files (the
    shipped rules by default); `start`: the family to start on; `period` [s]: the lap time;
    `params`: starting parameter values [SI] by name; `frame`: the path plane in the world;
    `sensor`: what the force sensor is (rated range [N], sample period [s], noise [N]) for
    the sensor-health check; `input`: `wrench` (a force/torque sensor at the tool) or
    `trackball` (a 6-DOF mouse, then `device=` carries its in-plane reading)."""

    def __init__(self, rules: Path | str | Sequence[Path | str] | None = None, *,
                 start: str, period: float = 8.0, params: dict[str, float] | None = None,
                 frame: PlaneFrame = DEFAULT_FRAME, seed: int = 0,
                 sensor: SensorSpec | None = None, input: str = "wrench",
                 trackball_gain: float = 20.0) -> None:
        from nudge.rules import rules_dir

        if input not in ("wrench", "trackball"):
            raise ValueError(f"input must be 'wrench' or 'trackball', got {input!r}")
        paths = [rules_dir()] if rules is None else (
            [rules] if isinstance(rules, (str, Path)) else list(rules))
        program = load_program(paths, roots=[rules_dir()])
        preprocessor = TrackballPreprocessor(gain=trackball_gain) if input == "trackball" \
            else None
        self.frame = frame
        self.input = input
        self._events: list[dict] = []
        self.network, self.traj = start_network(
            program, start=start, period=period, params=dict(params or {}), seed=seed,
            on_event=self._log, preprocessor=preprocessor,
            input_key=TRACKBALL if input == "trackball" else keys.WRENCH)
        self.network.preprocessing.sensor = sensor or SensorSpec(period=SAMPLE_PERIOD)
        self._key = TRACKBALL if input == "trackball" else keys.WRENCH
        self._client = self.network.board.client(
            "engine", writes=[self._key, keys.EE_POSITION, keys.EE_VELOCITY, keys.HALT])
        self._t = -math.inf
        if self.traj.lap.slowed:  # said, as `nudge sim` says it
            self._log("adjusted", {"t": 0.0, "field": "period", "asked": period,
                                   "used": round(self.traj.period, 6),
                                   "reason": "the lap would pass the lap speed limit"})

    def _log(self, kind: str, fields: dict) -> None:
        self._events.append(event_record(kind, fields))

    @property
    def last_t(self) -> float:
        """[s] the time of the latest sample (-inf before the first)."""
        return self._t

    @property
    def shape(self) -> str:
        return self.traj.family

    @property
    def params(self) -> dict[str, float]:
        return dict(self.traj.params)

    def halt(self, halted: bool) -> None:
        """A protective stop of the caller's arm: the reference waits while `halted`, and a
        push meanwhile is never read as a gesture (see docs/runtime.md)."""
        self._client.set(keys.HALT, bool(halted))

    def step(self, t: float, *, position: Vec3, velocity: Vec3, force: Vec3 | None = None,
             device: tuple[float, float] | None = None) -> Step:
        """One sample at time t [s] (never earlier than the last): the external force on the
        tool [N] (the sensor's reading with the tool's own gravity and inertia taken out),
        the tool tip's position [m] and velocity [m/s], all in the world frame; `device`:
        the trackball's in-plane reading, with `input="trackball"`. None for `force` or
        `device` means no reading this time (a dropout, as the health check sees it)."""
        if not math.isfinite(t) or t < self._t:
            raise ValueError(f"sample time {t!r} is not finite or goes back (last {self._t})")
        self._t = t
        frame, client = self.frame, self._client
        # Everything due before t runs on the previous sample; the new one is written at t,
        # so that its time on the blackboard is the sample's (the health check reads it).
        self.network.run_until(t - 1e-9)
        self.network.scheduler.advance_to(t)
        client.set(keys.EE_POSITION, frame.point_to_plane(position))
        client.set(keys.EE_VELOCITY, frame.vector_to_plane(velocity))
        reading = frame.vector_to_plane(force) if self.input == "wrench" and force is not None \
            else device if self.input == "trackball" else None
        if reading is not None:
            client.set(self._key, reading)
        self.network.run_until(t)
        entry = self.network.board.store.get(keys.REFERENCE)
        p, v, a = reference_at(entry, t) if entry is not None else self.traj.reference_floats(t)
        reference = Reference(frame.point_to_world(p), frame.vector_to_world(v),
                              frame.vector_to_world(a))
        events, self._events = tuple(self._events), []
        return Step(t, reference, self.traj.family, dict(self.traj.params), events)
