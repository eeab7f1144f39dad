"""The kinematic backend: the tool follows carttraj through a mass-spring-damper compliance.

No robot, no physics engine: the end effector sits at the reference plus a deflection d that
obeys m d'' + b d' + k d = F, where F is the operator's force. The wrist reading is F plus
seeded Gaussian noise. It is fast, which is what unit tests and large benchmarks need, and
it is honest about what preprocessing gets: a noisy force signal, not the script.
"""

from __future__ import annotations

import math

import numpy as np

from nudge.runtime import keys
from nudge.runtime.blackboard import Blackboard
from nudge.runtime.reference import reference_at

from .operator import ScriptedOperator

MASS = 3.0  # [kg] apparent mass of the tool
STIFFNESS = 3000.0  # [N/m]: 15 N deflects it 5 mm
DAMPING_RATIO = 0.8  # [-] well damped, no ring after a nudge


class KinematicBackend:
    name = "plant"

    def __init__(self, board: Blackboard, operator: ScriptedOperator, *, seed: int = 0,
                 noise: float = 0.0, dt: float = 1e-3, mass: float = MASS,
                 stiffness: float = STIFFNESS, damping_ratio: float = DAMPING_RATIO):
        """noise [N] std dev per axis; dt [s]; mass [kg]; stiffness [N/m]."""
        self.period = dt
        self.operator = operator
        self.mass, self.stiffness = mass, stiffness
        self.damping = damping_ratio * 2.0 * math.sqrt(stiffness * mass)  # [N s/m]
        self.noise = noise
        self.rng = np.random.default_rng(seed)
        self.client = board.client(self.name, reads=[keys.REFERENCE],
                                   writes=[keys.EE_POSITION, keys.EE_VELOCITY, keys.WRENCH])
        self.deflection = np.zeros(2)
        self.deflection_rate = np.zeros(2)
        self.position = np.zeros(2)
        self.velocity = np.zeros(2)
        self.applied = np.zeros(2)  # the operator's force now [N], for the trace
        self.reference = np.zeros(2)

    def tick(self, t: float) -> None:
        entry = self.client.entry(keys.REFERENCE)
        if entry is None:
            return
        ref_pos, ref_vel, _ = (np.array(v) for v in reference_at(entry, t))
        self.reference = ref_pos
        here = ref_pos + self.deflection
        self.applied = self.operator.force(t, here, ref_vel + self.deflection_rate)
        accel = (self.applied - self.damping * self.deflection_rate
                 - self.stiffness * self.deflection) / self.mass
        self.deflection_rate = self.deflection_rate + accel * self.period
        self.deflection = self.deflection + self.deflection_rate * self.period
        self.position = ref_pos + self.deflection
        self.velocity = ref_vel + self.deflection_rate
        reading = self.applied + (self.rng.normal(0.0, self.noise, 2) if self.noise else 0.0)
        self.client.set(keys.EE_POSITION, self.position)
        self.client.set(keys.EE_VELOCITY, self.velocity)
        self.client.set(keys.WRENCH, reading)
