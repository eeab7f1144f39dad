"""The kinematic backend: the tool follows carttraj through a mass-spring-damper compliance.

No robot, no physics engine: the end effector sits at the reference plus a deflection d that
obeys m d'' + b d' + k d = F, where F is the operator's force, integrated at 1 kHz. The wrist
reading, at 500 Hz, is F plus seeded Gaussian noise. It is fast, which is what unit tests
and large benchmarks need, and it is honest about what preprocessing gets: a noisy force
signal, not the script.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence

import numpy as np

from nudge.runtime import keys
from nudge.runtime.blackboard import Blackboard
from nudge.runtime.reference import reference_at
from nudge.runtime.sensor_health import SensorSpec

from .hand import Hand
from .sensor_faults import WRIST_RANGE, Fault, SensorFaults

MASS = 3.0  # [kg] apparent mass of the tool
STIFFNESS = 3000.0  # [N/m]: 15 N deflects it 5 mm
DAMPING_RATIO = 0.8  # [-] well damped, no ring after a nudge
# The wrist sensor is read at 500 Hz (preprocessing's rate); the compliance is integrated at
# 1 kHz between two readings.
SUBSTEPS = 2
NOISE_BLOCK = 1024  # sensor noise samples drawn at once


class KinematicBackend:
    name = "plant"

    def __init__(self, board: Blackboard, operator: Hand, *, seed: int = 0,
                 noise: float = 0.0, dt: float = 1e-3, substeps: int = SUBSTEPS,
                 mass: float = MASS, stiffness: float = STIFFNESS,
                 damping_ratio: float = DAMPING_RATIO, faults: Sequence[Fault] = ()):
        """noise [N] std dev per axis; dt [s] the integration step, `substeps` of them per
        published sample; mass [kg]; stiffness [N/m]; faults: lies the wrist reading tells
        (the compliance still feels the operator's force)."""
        self.dt = dt
        self.substeps = substeps
        self.period = dt * substeps
        # [s] how long before a tick's time each of its substeps ends (the last at the tick)
        self._substep_offsets = tuple(step * dt for step in range(substeps - 1, -1, -1))
        self.operator = operator
        self.mass, self.stiffness = mass, stiffness
        self.damping = damping_ratio * 2.0 * math.sqrt(stiffness * mass)  # [N s/m]
        self.noise = noise
        self.rng = np.random.default_rng(seed)
        self.client = board.client(self.name, reads=[keys.REFERENCE],
                                   writes=[keys.EE_POSITION, keys.EE_VELOCITY, keys.WRENCH])
        self._deflection = (0.0, 0.0)
        self._deflection_rate = (0.0, 0.0)
        self.position = (0.0, 0.0)
        self.velocity = (0.0, 0.0)
        self.applied = (0.0, 0.0)  # the operator's force now [N], for the trace
        self.reference = (0.0, 0.0)
        self._noise = _noise_pairs(self.rng, noise) if noise else None
        # What the wrist sensor's maker would state, for preprocessing's health check.
        self.sensor_spec = SensorSpec(range=WRIST_RANGE, period=self.period, noise=noise)
        self.faults = SensorFaults(faults, self.sensor_spec) if faults else None

    def tick(self, t: float) -> None:
        """`substeps` integration steps up to t, then one published sample. In plain floats:
        numpy's per-call cost on two-element vectors would be most of the work."""
        entry = self.client.entry(keys.REFERENCE)
        if entry is None:
            return
        dx, dz = self._deflection
        ux, uz = self._deflection_rate
        dt, m, b, k = self.dt, self.mass, self.damping, self.stiffness
        force_xz = self.operator.force_xz
        for before in self._substep_offsets:
            ts = t - before
            (rx, rz), (rvx, rvz), _ = reference_at(entry, ts)
            fx, fz = force_xz(ts, rx + dx, rz + dz, rvx + ux, rvz + uz)
            ux += (fx - b * ux - k * dx) / m * dt
            uz += (fz - b * uz - k * dz) / m * dt
            dx += ux * dt
            dz += uz * dt
        self._deflection, self._deflection_rate = (dx, dz), (ux, uz)
        self.reference = (rx, rz)
        self.position = (rx + dx, rz + dz)
        self.velocity = (rvx + ux, rvz + uz)
        self.applied = (fx, fz)
        if self._noise is not None:
            nx, nz = next(self._noise)
            fx, fz = fx + nx, fz + nz
        publish = self.client.set
        publish(keys.EE_POSITION, self.position)
        publish(keys.EE_VELOCITY, self.velocity)
        reading = (fx, fz) if self.faults is None else self.faults.reading(t, (fx, fz))
        if reading is not None:  # None: a dropout, nothing published
            publish(keys.WRENCH, reading)


def _noise_pairs(rng: np.random.Generator, sd: float) -> Iterator[list[float]]:
    """Sensor noise, one [x, z] pair per reading, drawn NOISE_BLOCK pairs at a time: the
    same numbers as one draw per reading (numpy's normal fills a block in the order of
    single draws), for a fraction of the per-call cost."""
    while True:
        yield from rng.normal(0.0, sd, (NOISE_BLOCK, 2)).tolist()
