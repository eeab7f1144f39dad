"""A simulated trackball (or 6-DOF mouse) on the table: the paper's alternative input.

With it the operator does not touch the robot: the scripted nudges become device readings
(force / gain, in the device's own units), which pretb scales back to an equivalent force.
The tool is not deflected, so preprocessing gets the intention without the physical push.
"""

from __future__ import annotations

import numpy as np

from nudge.runtime import keys
from nudge.runtime.blackboard import Blackboard
from nudge.runtime.utility_agents import TRACKBALL

from .operator import ScriptedOperator

GAIN = 20.0  # [N per unit reading]: a full deflection of the ball reads as 20 N


class TrackballDevice:
    name = "trackball"

    def __init__(self, board: Blackboard, operator: ScriptedOperator, *, gain: float = GAIN,
                 period: float = 1e-3, noise: float = 0.0, seed: int = 0):
        """gain [N / reading unit]; period [s]; noise [reading units] std dev."""
        self.operator = operator
        self.gain = gain
        self.period = period
        self.noise = noise
        self.rng = np.random.default_rng(seed + 7919)
        self.client = board.client(self.name, reads=[keys.EE_POSITION, keys.EE_VELOCITY],
                                   writes=[TRACKBALL])

    def tick(self, t: float) -> None:
        position = self.client.get(keys.EE_POSITION)
        if position is None:
            return
        velocity = self.client.get(keys.EE_VELOCITY)
        force = self.operator.force(t, position, velocity if velocity is not None
                                    else np.zeros(2))
        reading = force / self.gain
        if self.noise:
            reading = reading + self.rng.normal(0.0, self.noise, 2)
        self.client.set(TRACKBALL, reading)
