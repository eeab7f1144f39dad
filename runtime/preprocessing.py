"""Preprocessing (the paper's preft and pretb): wrench samples in, `Impulse` records out.

`ForcePreprocessor.update(t, force_xz, position_xz, velocity_xz, path)` is fed every sensor
sample (a few hundred Hz) and returns an `Impulse` when one ends, else None. It is a plain
class with no blackboard so that it can be tested alone; the agent layer wraps it.
`TrackballPreprocessor` takes a trackball or 6-DOF mouse reading instead of a force and
scales it by a gain into an equivalent force, so the two inputs are interchangeable.

Direction of travel: the impulse itself pushes the arm off its path, so the measured
velocity during the impulse points partly along the force and would bias `velocity_angle`
towards 0. The direction used is the tangent of the CURRENT path's segment nearest to the
application point instead; on an open path (travelled both ways) its sign is taken from
the velocity measured just before the impulse (or its mean during it, if the arm was still).

Features (`Impulse.features`; angles in degrees, counter-clockwise positive). The contract
computed here needs no family's names:

| name | unit, values | meaning |
|---|---|---|
| velocity_angle | deg [-180, 180) | travel direction to force: 0 along, +-180 against |
| radial_angle | deg [-180, 180) | outward (point - centre) to force: 0 out, +-180 in |
| vertical_angle | deg [-180, 180) | up (+z) to force: 0 up, +-180 down, +-90 horizontal |
| magnitude | N | norm of the mean force vector |
| duration | s | length of the impulse window |
| side_kind | horizontal, vertical, diagonal, curved | current path's segment nearest the point |
| axis_change | none, same, alternate | dominant force axis vs the previous impulse's |
| since_previous | s | previous impulse's end to this start; 1e3 when none |
| force_axis | horizontal, vertical | dominant axis of the mean force |
| velocity_skew | deg [0, 45] | from velocity_angle to the nearest multiple of 90 |
| axis_angle | deg [0, 45] | from the force to the nearest of horizontal or vertical |

Every other feature is declared in the rule files with a definition (rules/features.nudge:
`corner_distance`, `box_corner_distance`, `hypotenuse_distance`, `hypotenuse_angle`,
`quadrant`, `side`, `previous_side`, `normal_angle`; a new shape's file may add its own) and
is computed by `GeometricFeatures` on the families drawn with the current parameters.

The dominant axis is horizontal when abs(fx) >= abs(fz), else vertical. "Previous" means
the last impulse that ended at most `memory` seconds (default 30 s: over two laps of a slow
path) before this one started; older ones count as none. The application point is the
force-weighted mean of the measured positions during the impulse. Full table and
rationale: docs/preprocessing.md.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from .features import (
    ANGLE_FEATURE_NAMES,
    FEATURE_NAMES,
    GeometricFeatures,
    compute_features,
    shipped_geometry,
)
from .impulses import Impulse, ImpulseDetector, ImpulseWindow
from .paths import Path

__all__ = [
    "FEATURE_NAMES",
    "ForcePreprocessor",
    "Impulse",
    "TrackballPreprocessor",
]


def _vec2(value: object) -> np.ndarray:
    arr = np.array(value, dtype=float).reshape(-1)  # a copy: callers may reuse buffers
    if arr.shape != (2,):
        raise ValueError(f"expected a planar [x, z] pair, got shape {np.shape(value)}")
    return arr


class ForcePreprocessor:
    """preft: impulses from the external force on the tool, in path coordinates [N]."""

    source = "force"

    def __init__(self, *, on_threshold: float = 3.0, off_threshold: float = 1.5,
                 hold_time: float = 0.05, min_duration: float = 0.05,
                 max_duration: float = 2.0, memory: float = 30.0,
                 still_speed: float = 0.005,
                 geometric: GeometricFeatures | None = None) -> None:
        """`geometric`: the rule files' computed features (default: the shipped ones)."""
        self.detector = ImpulseDetector(
            on_threshold=on_threshold, off_threshold=off_threshold, hold_time=hold_time,
            min_duration=min_duration, max_duration=max_duration)
        self.memory = memory  # [s] how long a previous impulse is remembered
        self.still_speed = still_speed  # [m/s] below this a velocity gives no direction
        self._latest: object = (0.0, 0.0)  # [N] latest force sample, as it came
        self.last_impulse: Impulse | None = None
        self.geometric = geometric

    @property
    def geometric(self) -> GeometricFeatures:
        """The shipped rules' features are loaded only when asked for: a network sets its
        own program's before any impulse, and loading the shipped files twice cost start-up
        a tenth of a second."""
        if self._geometric is None:
            self._geometric = shipped_geometry()
        return self._geometric

    @geometric.setter
    def geometric(self, value: GeometricFeatures | None) -> None:
        self._geometric = value

    @property
    def angle_features(self) -> tuple[str, ...]:
        """Every angle among the features, built-in and computed (read once an impulse)."""
        return ANGLE_FEATURE_NAMES + self.geometric.angles

    @property
    def active(self) -> bool:
        return self.detector.active

    @property
    def force(self) -> np.ndarray:
        """[N] the latest force sample (the "current state" of the input)."""
        return _vec2(self._latest)

    @force.setter
    def force(self, value: np.ndarray) -> None:
        self._latest = value

    def reset(self) -> None:
        self.detector.reset()
        self._latest = (0.0, 0.0)
        self.last_impulse = None

    def discard(self) -> bool:
        """A sensor fault: drop the impulse in progress unseen; detection re-arms after the
        force is released. Returns whether an impulse was in progress."""
        return self.detector.discard()

    def update(self, t: float, force_xz: Sequence[float] | np.ndarray,
               position_xz: Sequence[float] | np.ndarray,
               velocity_xz: Sequence[float] | np.ndarray, path: Path) -> Impulse | None:
        """Feed one sample; returns the Impulse that this sample completed, if any."""
        detector = self.detector
        if not detector.active and \
                math.hypot(force_xz[0], force_xz[1]) <= detector.on_threshold:
            # the common case, at the sensor's rate: nothing is going on; no arrays
            self._latest = force_xz
            detector.idle(velocity_xz)
            return None
        self.force = _vec2(force_xz)
        window = self.detector.update(float(t), self.force, _vec2(position_xz),
                                      _vec2(velocity_xz))
        if window is None:
            return None
        impulse = self._impulse(window, path)
        if impulse.magnitude < detector.on_threshold:
            return None  # noise that crossed the threshold, or a push that cancelled itself
        if not impulse.truncated:  # a lean is no one's previous nudge
            self.last_impulse = replace(impulse, previous=None)  # one level, not a chain
        return impulse

    def _direction(self, window: ImpulseWindow, point: np.ndarray, path: Path) -> np.ndarray:
        tangent = path.tangent_at_point(point)
        if path.closed:
            return tangent
        for v in (window.velocity_before, window.velocity.mean(axis=0)):
            along = float(np.dot(tangent, v))
            if np.hypot(*v) > self.still_speed and along != 0.0:
                return tangent * np.sign(along)
        return tangent

    def _impulse(self, window: ImpulseWindow, path: Path) -> Impulse:
        weights = np.linalg.norm(window.force, axis=1)
        point = weights @ window.position / weights.sum()
        mean_force = window.force.mean(axis=0)
        duration = window.t_end - window.t_start
        direction = self._direction(window, point, path)
        last = self.last_impulse
        previous = last if last is not None and \
            window.t_start - last.t_end <= self.memory else None
        features = compute_features(point, mean_force, direction, path, duration=duration,
                                    t_start=window.t_start, previous=previous,
                                    geometric=self.geometric)
        magnitude = float(np.hypot(*mean_force))
        return Impulse(
            t_start=window.t_start, t_end=window.t_end,
            point=(float(point[0]), float(point[1])),
            mean_force=(float(mean_force[0]), float(mean_force[1])),
            magnitude=magnitude, duration=duration, features=features,
            direction=(float(direction[0]), float(direction[1])),
            peak=float(weights.max()), impulse=magnitude * duration,
            truncated=window.truncated, source=self.source, previous=previous)


class TrackballPreprocessor(ForcePreprocessor):
    """pretb: a trackball or 6-DOF mouse reading scaled to an equivalent force.

    `gain` [N per reading unit] maps the reading to newtons, so the thresholds stay in N;
    `axes` picks the reading components that become (fx, fz): (0, 1) for a table trackball
    (right, away-from-operator -> up), (0, 2) for a 6-DOF mouse twist [tx, ty, tz, rx, ry, rz].
    """

    source = "trackball"

    def __init__(self, *, gain: float = 20.0, axes: tuple[int, int] = (0, 1),
                 **thresholds: float) -> None:
        super().__init__(**thresholds)
        self.gain = gain  # [N / reading unit]; 20 N at full deflection of a [-1, 1] reading
        self.axes = axes

    def equivalent_force(self, reading: Sequence[float] | np.ndarray) -> np.ndarray:
        r = np.asarray(reading, dtype=float).reshape(-1)
        return self.gain * r[list(self.axes)]

    def update(self, t: float, reading: Sequence[float] | np.ndarray,  # type: ignore[override]
               position_xz: Sequence[float] | np.ndarray,
               velocity_xz: Sequence[float] | np.ndarray, path: Path) -> Impulse | None:
        """Feed one device reading; same contract as ForcePreprocessor.update."""
        return super().update(t, self.equivalent_force(reading), position_xz, velocity_xz,
                              path)
