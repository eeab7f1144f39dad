"""carttraj: the Cartesian reference generator (paper section 4.3).

`CartTraj.reference(t)` gives the position, velocity and acceleration the controller tracks.
Only carttraj moves the reference: agents ask for a family or parameter change through
`set_path`, and the reference then slides onto the new path instead of jumping.

Transition design: at the change time t0 the new lap is joined at the phase whose state is
closest to the current reference (`Lap.phase_near`), and the reference is the quintic blend
old + sigma(u) (new - old), u = (t - t0)/T. sigma has zero first and second derivatives at
both ends, so position, velocity and acceleration are continuous. The blend adds
sigma'/T (new - old) to the velocity, so T is the shortest duration (from 0.3 s, growing by
30 %) for which sampling the blend at 1 ms keeps the speed under `speed_limit` and the
acceleration under `accel_limit`. Laps cruise at most at `lap_speed_max` (0.85 of the limit
at most): the headroom guarantees that a blend of at most 30 s always exists, because two
paths in the parameter bounds are never more than 0.5 m apart. A change requested during a
transition blends from the blended reference; if no blend fits, it starts when the running
transition ends. The alternative, rejected, was to slow both laps during the blend: it needs
a third timing law and still cannot bound the separation term.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .halt_clock import HaltClock
from .lap_point import LapPoint
from .laps import Lap, LapLimits
from .paths import FamilyCatalog, Path, PathParams, shipped_catalog

__all__ = ["CartTraj", "PathChange", "ISO_REDUCED_SPEED", "PERIOD_BOUNDS"]

ISO_REDUCED_SPEED = 0.25  # [m/s] ISO 10218-1 reduced speed: the reference never exceeds it
PERIOD_BOUNDS = (2.0, 120.0)  # [s] lap period requested
TRANSITION_MIN = 0.3  # [s] shortest blend tried
TRANSITION_MAX = 30.0  # [s] longest blend tried
TRANSITION_GROWTH = 1.3  # factor between tried blend durations
CHECK_DT = 1e-3  # [s] sampling step used to verify a blend
MAX_LAP_SHARE = 0.85  # lap_speed_max may be at most this share of speed_limit


@dataclass(frozen=True)
class PathChange:
    """What `set_path` did: the path actually used and how the reference gets there."""

    t: float  # [s] time of the request
    family: str
    params: PathParams  # after clamping
    period_requested: float  # [s] after clamping to PERIOD_BOUNDS
    period: float  # [s] effective period (longer when slowed)
    speed: float  # [m/s] cruise speed of the new lap
    slowed: bool  # the period asked for more than the speed or acceleration caps
    clamped: dict[str, tuple[float, float]] = field(hash=False)  # name -> (asked, used)
    transition_start: float = 0.0  # [s] when the blend starts (t, unless queued)
    transition_time: float = 0.0  # [s] blend duration; 0 for the first path or no change


class _LapMotion:
    """A lap whose lap time 0 is at `t_origin`."""

    def __init__(self, lap: Lap, t_origin: float) -> None:
        self.lap, self.t_origin = lap, t_origin
        self._point = LapPoint(lap)

    def state(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self.lap.state(np.asarray(t, dtype=float) - self.t_origin)

    def state1(self, t: float):
        """The same at one time, in floats (the 1 kHz path)."""
        return self._point.state(t - self.t_origin)


class _Blend:
    """Quintic blend from `old` to `new` over [t0, t0 + duration]."""

    def __init__(self, old: _LapMotion | _Blend, new: _LapMotion, t0: float,
                 duration: float) -> None:
        self.old, self.new, self.t0, self.duration = old, new, t0, duration

    @property
    def t_end(self) -> float:
        return self.t0 + self.duration

    def state(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        t = np.asarray(t, dtype=float)
        T = self.duration
        u = np.clip((t - self.t0) / T, 0.0, 1.0)[..., None]
        sig = u**3 * (10 - 15 * u + 6 * u**2)
        dsig = 30 * u**2 * (1 - u) ** 2 / T
        ddsig = 60 * u * (1 - u) * (1 - 2 * u) / T**2
        po, vo, ao = self.old.state(t)
        pn, vn, an = self.new.state(t)
        dp, dv = pn - po, vn - vo
        return (po + sig * dp, vo + sig * dv + dsig * dp,
                ao + sig * (an - ao) + 2 * dsig * dv + ddsig * dp)

    def state1(self, t: float):
        """The same blend at one time, in floats (the 1 kHz path)."""
        T = self.duration
        u = min(max((t - self.t0) / T, 0.0), 1.0)
        sig = u**3 * (10 - 15 * u + 6 * u**2)
        dsig = 30 * u**2 * (1 - u) ** 2 / T
        ddsig = 60 * u * (1 - u) * (1 - 2 * u) / T**2
        (po, vo, ao), (pn, vn, an) = self.old.state1(t), self.new.state1(t)
        out_p, out_v, out_a = [], [], []
        for k in (0, 1):
            dp, dv = pn[k] - po[k], vn[k] - vo[k]
            out_p.append(po[k] + sig * dp)
            out_v.append(vo[k] + sig * dv + dsig * dp)
            out_a.append(ao[k] + sig * (an[k] - ao[k]) + 2 * dsig * dv + ddsig * dp)
        return tuple(out_p), tuple(out_v), tuple(out_a)


class CartTraj:
    """Reference generator for the current (family, params, period).

    Speeds in [m/s], accelerations in [m/s^2], lengths in [m], times in [s]. `t` passed to
    `reference` is the controller clock and should not go backwards past a finished
    transition (finished transitions are forgotten).
    """

    def __init__(self, family: str, *, catalog: FamilyCatalog | None = None,
                 period: float = 8.0, t0: float = 0.0, center: object = (0.0, 0.0),
                 speed_limit: float = ISO_REDUCED_SPEED, lap_speed_max: float = 0.20,
                 accel_limit: float = 5.0, lap_accel_max: float = 4.0,
                 corner_radius: float = 0.01, ramp_time: float = 0.3,
                 **params: float) -> None:
        """`params`: parameter values by name (the catalogue's defaults for the rest);
        `catalog`: the families to draw from (default: the shipped rule files')."""
        if not 0.0 < speed_limit <= ISO_REDUCED_SPEED:
            raise ValueError(f"speed_limit must be in (0, {ISO_REDUCED_SPEED}] m/s, "
                             f"got {speed_limit}")
        if not 0.0 < lap_speed_max <= MAX_LAP_SHARE * speed_limit:
            raise ValueError(f"lap_speed_max must be in (0, {MAX_LAP_SHARE * speed_limit:.4f}]"
                             f" m/s (headroom for transitions), got {lap_speed_max}")
        if not 0.0 < lap_accel_max < accel_limit:
            raise ValueError("need 0 < lap_accel_max < accel_limit, got "
                             f"{lap_accel_max} and {accel_limit}")
        self.speed_limit, self.accel_limit = speed_limit, accel_limit
        self.limits = LapLimits(lap_speed_max, lap_accel_max, corner_radius, ramp_time)
        self.catalog = catalog if catalog is not None else shipped_catalog()
        self.center = np.array(center, dtype=float).reshape(2)
        lap, change = self._make_lap(t0, family, params, period)
        self._motion: _LapMotion | _Blend = _LapMotion(lap, t0)
        self._lap = lap
        self.last_change = change
        self.clock = HaltClock()  # path time: stands still while the plant asks for a halt

    # --- state -----------------------------------------------------------------------
    @property
    def lap(self) -> Lap:
        return self._lap

    @property
    def path(self) -> Path:
        """The current (target) path, for preprocessing's geometric queries."""
        return self._lap.path

    @property
    def family(self) -> str:
        return self._lap.path.family

    @property
    def params(self) -> PathParams:
        return self._lap.path.params

    @property
    def uses(self) -> tuple[str, ...]:
        """The parameters the current family is drawn from."""
        return self.catalog.get(self.family).uses

    @property
    def period(self) -> float:
        """[s] effective lap period."""
        return self._lap.period

    def in_transition(self, t: float) -> bool:
        t = self.clock.tau(t)
        return isinstance(self._motion, _Blend) and t < self._motion.t_end

    def halt(self, t: float) -> None:
        """From run time t the reference waits where it is (a protective stop)."""
        self.clock.halt(t)

    def release(self, t: float) -> None:
        """From run time t the reference sets off again, ramping up to lap speed."""
        self.clock.release(t)

    @property
    def halted(self) -> bool:
        return self.clock.halted

    def leaving(self, t: float) -> tuple[Lap, float] | None:
        """While a blend runs at t: the lap being left and how far the blend has gone, from
        0 to 1 (for a display that fades the old path out); None otherwise."""
        motion = self._motion
        t = self.clock.tau(t)
        if not isinstance(motion, _Blend) or t >= motion.t_end:
            return None
        old = motion.old
        while isinstance(old, _Blend):
            old = old.new
        return old.lap, max(0.0, (t - motion.t0) / motion.duration)

    # --- reference -------------------------------------------------------------------
    def _prune(self, t: float) -> None:
        while isinstance(self._motion, _Blend) and t >= self._motion.t_end:
            self._motion = self._motion.new

    def reference(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(position[2], velocity[2], acceleration[2]) at run time t, in path coordinates."""
        p, v, a = self.reference_floats(t)
        return np.array(p), np.array(v), np.array(a)

    def reference_floats(self, t: float):
        """The same as `reference`, as tuples of floats: what carttraj publishes."""
        if not self.clock.ever_halted:
            self._prune(t)
            return self._motion.state1(float(t))
        tau, rate, rate_dot = self.clock.at(t)
        self._prune(tau)
        p, (vx, vz), (ax, az) = self._motion.state1(float(tau))
        r2 = rate * rate
        return p, (vx * rate, vz * rate), (ax * r2 + vx * rate_dot, az * r2 + vz * rate_dot)

    def references(self, ts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Vectorised `reference` over path times ts (shape (n,) -> three (n, 2) arrays):
        the current motion's state, ignoring any halt (for drawing it)."""
        return self._motion.state(np.asarray(ts, dtype=float))

    # --- changes ---------------------------------------------------------------------
    def _make_lap(self, t: float, family: str, values, period: float
                  ) -> tuple[Lap, PathChange]:
        fam = self.catalog.get(family)
        params, clamped = self.catalog.clamp(fam.name, values)
        period_used = float(np.clip(period, *PERIOD_BOUNDS))
        if period_used != period:
            clamped["period"] = (float(period), period_used)
        lap = Lap(self.catalog.path(fam.name, params, center=self.center), period_used,
                  self.limits)
        change = PathChange(t, fam.name, params, period_used, lap.period, lap.speed,
                            lap.slowed, clamped)
        return lap, change

    def set_path(self, t: float, *, family: str | None = None, period: float | None = None,
                 **params: float | None) -> PathChange:
        """Move onto a new family and/or parameter values from run time t; None keeps the
        current. During a halt the change is planned at the halted path time, so its blend
        runs when the reference sets off again."""
        t = self.clock.tau(t)
        values = {**dict(self.params), **{k: v for k, v in params.items() if v is not None}}
        lap, change = self._make_lap(
            t, family if family is not None else self.family, values,
            period if period is not None else self._lap.period_requested)
        if (change.family, change.params, change.period_requested) == (
                self.family, self.params, self._lap.period_requested):
            self.last_change = replace(change, transition_start=t)
            return self.last_change
        self._prune(t)
        blend = self._plan(self._motion, lap, t)
        if blend is None and isinstance(self._motion, _Blend):
            start = self._motion.t_end
            blend = self._plan(self._motion.new, lap, start)
        if blend is None:  # excluded by the headroom argument in the module docstring
            raise RuntimeError("no transition within the speed and acceleration limits")
        self._motion, self._lap = blend, lap
        self.last_change = replace(change, transition_start=blend.t0,
                                   transition_time=blend.duration)
        return self.last_change

    def _plan(self, old: _LapMotion | _Blend, lap: Lap, t0: float) -> _Blend | None:
        """The shortest verified blend from `old` onto `lap` starting at t0, if any."""
        p0, v0, _ = old.state(np.asarray(t0))
        new = _LapMotion(lap, t0 - lap.phase_near(p0, v0))
        n = int(np.ceil(np.log(TRANSITION_MAX / TRANSITION_MIN) / np.log(TRANSITION_GROWTH)))
        for duration in np.minimum(TRANSITION_MIN * TRANSITION_GROWTH ** np.arange(n + 1),
                                   TRANSITION_MAX):
            blend = _Blend(old, new, t0, float(duration))
            if self._within_limits(blend):
                return blend
        return None

    def _within_limits(self, blend: _Blend) -> bool:
        ts = blend.t0 + np.arange(0.0, blend.duration + CHECK_DT, CHECK_DT)
        _, v, a = blend.state(ts)
        acc = np.linalg.norm(a, axis=-1)
        speed_margin = self.accel_limit * CHECK_DT / 2  # speed drift between samples
        return bool(np.max(np.linalg.norm(v, axis=-1)) <= self.speed_limit - speed_margin
                    and np.max(acc) <= self.accel_limit)
