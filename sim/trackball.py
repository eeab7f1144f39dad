"""A simulated trackball (or 6-DOF mouse) on the table: the paper's alternative input.

With it the operator does not touch the robot: the scripted nudges become device readings
(force / gain, in the device's own units), which pretb scales back to an equivalent force.
The tool is not deflected, so preprocessing gets the intention without the physical push.
A script's `faults:` lie in the device's reading, as they would in the wrist sensor's.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from nudge.runtime import keys
from nudge.runtime.blackboard import Blackboard
from nudge.runtime.sensor_health import SensorSpec
from nudge.runtime.utility_agents import TRACKBALL

from .hand import Hand
from .sensor_faults import WRIST_RANGE, Fault, SensorFaults

GAIN = 20.0  # [N per unit reading]: a full deflection of the ball reads as 20 N


class TrackballDevice:
    name = "trackball"

    def __init__(self, board: Blackboard, operator: Hand, *, gain: float = GAIN,
                 period: float = 1e-3, noise: float = 0.0, seed: int = 0,
                 faults: Sequence[Fault] = ()):
        """gain [N / reading unit]; period [s]; noise [reading units] std dev; faults:
        injected into the reading (sim/sensor_faults.py)."""
        self.operator = operator
        self.gain = gain
        self.period = period
        self.noise = noise
        self.rng = np.random.default_rng(seed + 7919)
        self.client = board.client(self.name, reads=[keys.EE_POSITION, keys.EE_VELOCITY],
                                   writes=[TRACKBALL])
        # Rated, like the wrist sensor, to WRIST_RANGE of equivalent force: a script does the
        # same on either input.
        self.sensor_spec = SensorSpec(range=WRIST_RANGE / gain, period=period, noise=noise)
        self.faults = SensorFaults(faults, self.sensor_spec) if faults else None

    def tick(self, t: float) -> None:
        position = self.client.get(keys.EE_POSITION)
        if position is None:
            return
        velocity = self.client.get(keys.EE_VELOCITY)
        vx, vz = (0.0, 0.0) if velocity is None else (float(velocity[0]), float(velocity[1]))
        force = np.array(self.operator.force_xz(t, float(position[0]), float(position[1]), vx,
                                                vz))
        reading = force / self.gain
        if self.noise:
            reading = reading + self.rng.normal(0.0, self.noise, 2)
        if self.faults is not None:
            reading = self.faults.reading(t, reading)
        if reading is not None:  # None: a dropout, nothing published
            self.client.set(TRACKBALL, reading)
