"""Impulse records and the threshold detector that cuts them out of a force signal.

The detector is a hysteresis state machine on |F| (newtons): an impulse starts when |F|
rises above `on_threshold`, and ends when |F| has stayed below `off_threshold` for
`hold_time`; its window runs from the first sample above `on_threshold` to the last sample
before the force fell below `off_threshold` (the sub-threshold tails are left out, so the
mean force is that of the window, slightly above the mean of a whole half-sine). Windows
shorter than `min_duration` are noise and dropped. A push longer than `max_duration` is
ended there and flagged `truncated`; detection then re-arms only after the force has been
released (below `off_threshold` for `hold_time`), so one long push gives one impulse.
`discard` drops an impulse in progress the same way (a sensor fault): nothing is emitted,
and detection re-arms once the force is released, so the rest of a push that was under way
is not taken for a nudge of its own.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

import numpy as np

__all__ = ["Impulse", "ImpulseDetector", "ImpulseWindow", "ShortPush"]


@dataclass(frozen=True)
class Impulse:
    """One completed nudge, with the features the fuzzy agents read (see preprocessing)."""

    t_start: float  # [s]
    t_end: float  # [s]
    point: tuple[float, float]  # [m] force-weighted mean application point [x, z]
    mean_force: tuple[float, float]  # [N] mean force vector [fx, fz] over the window
    magnitude: float  # [N] norm of mean_force
    duration: float  # [s] t_end - t_start
    features: dict[str, float | str] = field(hash=False)
    direction: tuple[float, float] = (1.0, 0.0)  # unit direction of travel used
    peak: float = 0.0  # [N] largest |F| in the window
    impulse: float = 0.0  # [N s] norm of the integral of F over the window
    truncated: bool = False  # ended at max_duration while still pushed
    source: str = "force"  # "force" (preft) or "trackball" (pretb)
    previous: Impulse | None = field(default=None, hash=False, compare=False, repr=False)


@dataclass(frozen=True)
class ImpulseWindow:
    """The samples of one detected impulse, before features are computed."""

    t: np.ndarray  # (n,) [s]
    force: np.ndarray  # (n, 2) [N]
    position: np.ndarray  # (n, 2) [m]
    velocity: np.ndarray  # (n, 2) [m/s]
    t_end: float  # [s]
    truncated: bool
    velocity_before: np.ndarray  # (2,) [m/s] last velocity sample before the impulse

    @property
    def t_start(self) -> float:
        return float(self.t[0])


@dataclass(frozen=True)
class ShortPush:
    """A push shorter than a nudge: dropped as an impulse, but a hard one is a blow."""

    t_start: float  # [s]
    t_end: float  # [s]
    peak: float  # [N] largest |F|
    point: tuple[float, float]  # [m] where it began


class _State(Enum):
    IDLE = "idle"
    ACTIVE = "active"
    RELEASE = "release"  # after a truncated impulse: wait for the force to go away


class ImpulseDetector:
    """Hysteresis detector; `update` returns an `ImpulseWindow` when an impulse ends."""

    def __init__(self, *, on_threshold: float = 3.0, off_threshold: float = 1.5,
                 hold_time: float = 0.05, min_duration: float = 0.05,
                 max_duration: float = 2.0) -> None:
        if not 0.0 <= off_threshold <= on_threshold:
            raise ValueError("need 0 <= off_threshold <= on_threshold, got "
                             f"{off_threshold} N and {on_threshold} N")
        if not 0.0 <= min_duration < max_duration or hold_time < 0.0:
            raise ValueError("need hold_time >= 0 and 0 <= min_duration < max_duration")
        self.on_threshold = on_threshold  # [N]
        self.off_threshold = off_threshold  # [N]
        self.hold_time = hold_time  # [s]
        self.min_duration = min_duration  # [s]
        self.max_duration = max_duration  # [s]
        self.reset()

    def take_short(self) -> ShortPush | None:
        """The latest push too short to be a nudge, once (None if none since the last call)."""
        short, self.short = self.short, None
        return short

    def reset(self) -> None:
        self.short: ShortPush | None = None
        self._state = _State.IDLE
        self._samples: list[tuple[float, np.ndarray, np.ndarray, np.ndarray]] = []
        self._below_since: float | None = None
        self._keep = 0
        self._velocity_before = np.zeros(2)

    @property
    def active(self) -> bool:
        """An impulse is in progress (or a truncated one is still being held)."""
        return self._state is not _State.IDLE

    def discard(self) -> bool:
        """Forget the impulse in progress, if any, and re-arm only after a release; returns
        whether one was in progress (a truncated one still held counts as none)."""
        discarded = self._state is _State.ACTIVE
        self._state, self._samples, self._below_since = _State.RELEASE, [], None
        return discarded

    def idle(self, velocity: object) -> None:
        """A sample below the on threshold while idle: only the velocity is kept (as it came;
        converted if an impulse follows)."""
        self._velocity_before = velocity

    def update(self, t: float, force: np.ndarray, position: np.ndarray,
               velocity: np.ndarray) -> ImpulseWindow | None:
        mag = float(np.hypot(force[0], force[1]))
        if self._state is _State.IDLE:
            if mag > self.on_threshold:
                self._state, self._below_since = _State.ACTIVE, None
                self._samples = [(t, force, position, velocity)]
            else:
                self._velocity_before = velocity
            return None
        if self._state is _State.RELEASE:
            if self._released(t, mag):
                self._state = _State.IDLE
            return None
        self._samples.append((t, force, position, velocity))
        if self._released(t, mag):
            return self._finish(self._keep, truncated=False)
        if self._below_since is None:
            self._keep = len(self._samples)
        if t - self._samples[0][0] >= self.max_duration:
            return self._finish(self._keep, truncated=True)
        return None

    def _released(self, t: float, mag: float) -> bool:
        """Track the time below the off threshold; True once it has lasted hold_time."""
        if mag >= self.off_threshold:
            self._below_since = None
            return False
        if self._below_since is None:
            self._below_since = t
            self._keep = len(self._samples) - 1
        return t - self._below_since >= self.hold_time

    def _finish(self, keep: int, *, truncated: bool) -> ImpulseWindow | None:
        samples = self._samples[:max(keep, 1)]
        t_end = self._below_since if (self._below_since is not None and not truncated) \
            else samples[-1][0]
        self._state = _State.RELEASE if truncated else _State.IDLE
        self._samples, self._below_since = [], None
        if t_end - samples[0][0] < self.min_duration:
            # too short for a nudge; kept for whoever reports blows (see `take_short`)
            peak = max(float(np.hypot(s[1][0], s[1][1])) for s in samples)
            self.short = ShortPush(samples[0][0], float(t_end), peak, tuple(
                float(c) for c in samples[0][2]))
            return None
        t, f, p, v = (np.array(col, dtype=float) for col in zip(*samples, strict=True))
        before = np.array(self._velocity_before, dtype=float).reshape(2)
        return ImpulseWindow(t, f, p, v, float(t_end), truncated, before)
