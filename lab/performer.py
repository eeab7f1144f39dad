"""The simulated operator: performs a gesture the way a person would, watching the robot.

A `Performer` pushes on the tool at the gesture's places, one impulse at a time, each in the
operator's own style (force, duration, profile, aim, timing, direction error). It looks at
the path the robot traces before every push, so a push lands where that path is now, and it
stops as soon as the robot does what it wants: the count of impulses it gave is the cost of
the gesture. Like the scripted operator it lives on the physics side: its force goes into
the plant, and preprocessing has to find it in the sensor signal.

`Disturbances` is the operator who wants nothing: accidental bumps and a hand resting on
the tool, at seeded random times.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from nudge.runtime.paths import FamilyCatalog, Path, PathParams
from nudge.sessions.operator import profile_value

from .gestures import Aim, Gesture, PlacePlanner

PROFILES = ("half_sine", "square", "ramp")
FORCE_RANGE = (6.0, 25.0)  # [N]
DURATION_RANGE = (0.12, 0.6)  # [s]
MAX_DIRECTION_ERROR = 20.0  # [deg]
MAX_AIM_ERROR = 0.02  # [m] along the path: early or late
REACHED = 0.009  # [m] a parameter counts as moved when it moved this much
CLOSE = 0.01  # [m] other parameters must stay this close to where they were
NEAR = 0.05  # [m] how close to the aim point the operator starts to time the push
STILL = 1e-3  # [m/s] slower than this the tool is dwelling
ON_TIME = 0.005  # [m] along the path: close enough to the aim point to push now


@dataclass(frozen=True)
class Style:
    """How one operator pushes. Per impulse the force varies by +-15 %, the duration by
    +-20 %, within the population's ranges."""

    force: float  # [N] typical peak force
    duration: float  # [s] typical impulse length
    profile: str
    direction_bias: float  # [deg] this operator's constant error
    direction_jitter: float  # [deg] per impulse, +- this; |bias| + jitter <= 20
    aim: float  # [m] along the path, +- this
    wait: tuple[float, float]  # [s] pause after an impulse before the next may start

    @classmethod
    def sample(cls, rng: np.random.Generator, period: float) -> Style:
        bias = float(rng.uniform(-10.0, 10.0))
        patient = rng.random() < 0.5  # one impulse per pass, or several as they come
        wait = (0.4 * period, 1.0 * period) if patient else (0.3, 0.5 * period)
        return cls(force=float(rng.uniform(*FORCE_RANGE)),
                   duration=float(rng.uniform(*DURATION_RANGE)),
                   profile=PROFILES[int(rng.integers(len(PROFILES)))],
                   direction_bias=bias,
                   direction_jitter=float(rng.uniform(0.0, MAX_DIRECTION_ERROR - abs(bias))),
                   aim=float(rng.uniform(0.0, MAX_AIM_ERROR)), wait=wait)


@dataclass
class _Push:
    aim: Aim
    force: float
    duration: float
    profile: str
    turn: float  # [rad] direction error
    path: Path  # the path as the operator saw it when planning
    s_aim: float  # [m] arc length of the aim point along it
    start: float | None = None
    vector: tuple[float, float] = (0.0, 0.0)


@dataclass
class Performance:
    """What the operator did: impulse start times, and when the robot did what it wanted."""

    fired: list[float] = field(default_factory=list)
    # what each push was, to replay it: (start [s], (fx, fz) peak [N], duration [s], profile)
    pushes: list[tuple[float, tuple[float, float], float, str]] = field(default_factory=list)
    reached: float | None = None  # [s] first time the robot's path was what was wanted
    impulses_to_intent: int | None = None


class _Pusher:
    """The force of one push at a time, timed on the tool's approach to the aim point."""

    def __init__(self) -> None:
        self.push: _Push | None = None

    def start_if_due(self, t: float, px: float, pz: float, vx: float, vz: float) -> bool:
        """Start so that the push is centred on the tool's passage through the aim point,
        timed along the path (a thin arm's other edge is near in space, not along it)."""
        push = self.push
        assert push is not None and push.start is None
        if math.hypot(push.aim.point[0] - px, push.aim.point[1] - pz) > NEAR:
            return False
        path = push.path
        here = path.closest((px, pz))
        speed = math.hypot(vx, vz)
        if speed < STILL:  # dwelling at an end of an open path
            due = abs(push.s_aim - here.s) <= ON_TIME
        else:
            if path.closed:
                ahead = (push.s_aim - here.s) % path.length
                if ahead > path.length / 2.0:
                    ahead -= path.length
            else:
                direction = path.segments[here.segment].direction
                forward = 1.0 if direction[0] * vx + direction[1] * vz >= 0.0 else -1.0
                ahead = (push.s_aim - here.s) * forward
            due = -ON_TIME <= ahead <= speed * push.duration / 2.0
        if not due:
            return False
        push.start = t
        push.vector = self._vector(push, vx, vz)
        return True

    @staticmethod
    def _vector(push: _Push, vx: float, vz: float) -> tuple[float, float]:
        if push.aim.direction is not None:
            dx, dz = push.aim.direction
        else:  # along or against the path there, the way the tool travels it
            tx, tz = push.aim.tangent
            sign = push.aim.motion * (1.0 if tx * vx + tz * vz >= 0.0 else -1.0)
            dx, dz = sign * tx, sign * tz
        c, s = math.cos(push.turn), math.sin(push.turn)
        return push.force * (c * dx - s * dz), push.force * (s * dx + c * dz)

    def force(self, t: float) -> tuple[float, float] | None:
        """The force now, or None once the push is over."""
        push = self.push
        assert push is not None and push.start is not None
        u = (t - push.start) / push.duration
        if u > 1.0:
            return None
        scale = profile_value(push.profile, u)
        return scale * push.vector[0], scale * push.vector[1]


class Performer:
    """Performs `gesture` on a run whose traced path `sees()` returns (family, params)."""

    def __init__(self, gesture: Gesture, style: Style, catalog: FamilyCatalog,
                 sees: Callable[[], tuple[str, PathParams]], *, rng: np.random.Generator,
                 begin: float, period: float, max_impulses: int = 8) -> None:
        self.gesture, self.style, self.catalog = gesture, style, catalog
        self.sees = sees
        self.rng = rng
        self.period = period
        self.max_impulses = max_impulses
        self.planner = PlacePlanner(catalog, gesture.start)
        self.performance = Performance()
        self.start_params: PathParams | None = None
        self.not_before = begin
        self.done = False
        self._pusher = _Pusher()
        self._order = self._place_order()
        self._planned_at = 0.0
        self._next_look = 0.0

    def _place_order(self) -> list[int]:
        n = len(self.gesture.spec.places)
        if self.gesture.spec.order == "around":
            first = int(self.rng.integers(n))
            step = 1 if self.rng.random() < 0.5 else -1
            return [(first + step * k) % n for k in range(n)]
        return [int(i) for i in self.rng.permutation(n)]

    # --- what the operator wants, judged on the path it sees ----------------------------
    def wanted(self) -> bool:
        family, params = self.sees()
        if self.start_params is None:
            self.start_params = params
        return family == self.gesture.target_shape and \
            params_as_wanted(self.start_params, params, self.gesture.moves)

    # --- the force on the tool -----------------------------------------------------------
    def force_xz(self, t: float, px: float, pz: float, vx: float, vz: float
                 ) -> tuple[float, float]:
        pusher = self._pusher
        if pusher.push is not None and pusher.push.start is not None:
            f = pusher.force(t)
            if f is not None:
                return f
            pusher.push = None
            self.not_before = t + float(self.rng.uniform(*self.style.wait))
        if self.done or t < self.not_before:
            return 0.0, 0.0
        if t >= self._next_look:
            self._next_look = t + 0.01  # a person looks, not every millisecond
            if self.start_params is None or self.performance.fired:
                if self.wanted() and self.performance.fired:
                    self._finish(t, reached=True)
                    return 0.0, 0.0
            if len(self.performance.fired) >= self.max_impulses:
                self._finish(t, reached=False)
                return 0.0, 0.0
        if pusher.push is None or t - self._planned_at > 2.0 * self.period:
            pusher.push = self._plan(t)  # a push that never came is given up for the next
        if pusher.start_if_due(t, px, pz, vx, vz):
            push = pusher.push
            self.performance.fired.append(t)
            self.performance.pushes.append((t, push.vector, push.duration, push.profile))
            f = pusher.force(t)
            return f if f is not None else (0.0, 0.0)
        return 0.0, 0.0

    def _finish(self, t: float, *, reached: bool) -> None:
        self.done = True
        if reached:
            self.performance.reached = t
            self.performance.impulses_to_intent = len(self.performance.fired)

    def _plan(self, t: float) -> _Push:
        self._planned_at = t
        style, rng = self.style, self.rng
        places = self.gesture.spec.places
        index = self._order[len(self.performance.fired) % len(self._order)]
        family, params = self.sees()
        aim = self.planner.resolve(places[index], params, rng)
        clamped, _ = self.catalog.clamp(family, params)
        path = self.catalog.path(family, clamped)
        # early or late: the aim moved along the path the operator sees
        s = path.closest(aim.point).s + float(rng.uniform(-style.aim, style.aim))
        s = s % path.length if path.closed else min(max(s, 0.0), path.length)
        p = path.point_at(s)
        aim = Aim((float(p[0]), float(p[1])), aim.direction, aim.motion, aim.tangent)
        force = float(np.clip(style.force * rng.uniform(0.85, 1.15), *FORCE_RANGE))
        duration = float(np.clip(style.duration * rng.uniform(0.8, 1.2), *DURATION_RANGE))
        error = style.direction_bias + float(rng.uniform(-style.direction_jitter,
                                                         style.direction_jitter))
        return _Push(aim, force, duration, style.profile, math.radians(error), path, s)


def params_as_wanted(start: Mapping[str, float], now: Mapping[str, float],
                     moves: Mapping[str, int]) -> bool:
    """Each parameter asked for moved at least REACHED the asked way; the others stayed
    within CLOSE of where they were."""
    for name, before in start.items():
        delta = now.get(name, before) - before
        if name in moves:
            if delta * moves[name] < REACHED:
                return False
        elif abs(delta) > CLOSE:
            return False
    return True


@dataclass(frozen=True)
class Disturbance:
    """One thing the operator did not mean: a bump or a resting hand."""

    t: float  # [s] start
    force: tuple[float, float]  # [N] peak force vector
    duration: float  # [s]
    profile: str  # "half_sine" for a bump; "lean" rises and falls slowly
    rise: float = 0.0  # [s] for a lean: how long the hand takes to settle, and to lift


class Disturbances:
    """A seeded stream of bumps or leans; the operator wants nothing."""

    def __init__(self, events: list[Disturbance]) -> None:
        self.events = sorted(events, key=lambda e: e.t)
        self._next = 0

    def force_xz(self, t: float, px: float, pz: float, vx: float, vz: float
                 ) -> tuple[float, float]:
        while self._next < len(self.events) and \
                t > self.events[self._next].t + self.events[self._next].duration:
            self._next += 1
        if self._next >= len(self.events):
            return 0.0, 0.0
        e = self.events[self._next]
        if t < e.t:
            return 0.0, 0.0
        scale = _lean(t - e.t, e.duration, e.rise) if e.profile == "lean" else \
            profile_value(e.profile, (t - e.t) / e.duration)
        return scale * e.force[0], scale * e.force[1]

    def force(self, t: float, position, velocity) -> np.ndarray:
        return np.array(self.force_xz(t, float(position[0]), float(position[1]),
                                      float(velocity[0]), float(velocity[1])))

    @classmethod
    def bumps(cls, rng: np.random.Generator, *, duration: float, period: float,
              every: float = 5.0) -> Disturbances:
        """Bumps at random times (on average one every `every` laps), in any direction,
        6 to 25 N, 0.05 to 0.3 s: knocks, not pushes."""
        events, t = [], float(rng.exponential(every * period))
        while t < duration - 1.0:
            angle = float(rng.uniform(0.0, 2.0 * math.pi))
            size = float(rng.uniform(*FORCE_RANGE))
            events.append(Disturbance(t, (size * math.cos(angle), size * math.sin(angle)),
                                      float(rng.uniform(0.05, 0.3)), "half_sine"))
            t += 1.0 + float(rng.exponential(every * period))
        return cls(events)

    @classmethod
    def leans(cls, rng: np.random.Generator, *, duration: float, period: float
              ) -> Disturbances:
        """A hand resting on the tool: 3 to 8 N, mostly downward, settling over 1 to 2 s and
        staying 3 to 10 s, then a pause of one to three laps."""
        events, t = [], float(rng.uniform(0.5, 1.5) * period)
        while t < duration - 1.0:
            angle = math.radians(-90.0 + float(rng.uniform(-45.0, 45.0)))
            size = float(rng.uniform(3.0, 8.0))
            length = float(rng.uniform(3.0, 10.0))
            events.append(Disturbance(t, (size * math.cos(angle), size * math.sin(angle)),
                                      length, "lean", rise=float(rng.uniform(1.0, 2.0))))
            t += length + float(rng.uniform(1.0, 3.0)) * period
        return cls(events)


def _lean(age: float, duration: float, rise: float) -> float:
    """A resting hand: a smooth settle over `rise`, a hold, and a smooth lift."""
    if age < 0.0 or age > duration:
        return 0.0
    edge = min(age, duration - age, rise) / rise
    return 0.5 - 0.5 * math.cos(math.pi * edge)
