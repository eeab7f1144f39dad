"""The arm's own blackboard: the keys and records its four agents exchange, and the path plane
in the floats they compute with.

Only the arm's agents (`physics_agent`, `servo_agents`) read and write these keys; what the
rest of the network reads (the wrench, the tool's position and velocity) goes under the
runtime's keys. See `mujoco_backend` for who writes what, and when.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from nudge.runtime import keys
from nudge.runtime.blackboard import Client, Entry
from nudge.runtime.reference import reference_at

from .model import PATH_ORIGIN, PATH_X_AXIS, PATH_Z_AXIS

ARM_STATE = "arm.state"  # ArmState: joint angles and velocities, tool-tip pose
ARM_TORQUE = "arm.torque"  # commanded joint torques [N m], (6,), already clamped
ARM_FAULTS = "arm.faults"  # how many times the physics had to undo a non-finite step
OS_SLOW = "os.slow"  # SlowTerms: J, Lambda, J^T Lambda, g at some recent q
OS_VELOCITY = "os.velocity"  # filtered tool twist (v [m/s], w [rad/s]), world, (6,)
SLOW_PERIOD = 0.01  # [s] osslow, 100 Hz
SERVO_PERIOD = 0.001  # [s] osppos and velos, 1 kHz

# Path plane axes as columns: world = PATH_ORIGIN + AXES @ p_xz; `to_path` goes back.
AXES = np.stack([PATH_X_AXIS, PATH_Z_AXIS], axis=1)
# The same axes and origin as float tuples: 1 kHz arithmetic on 3-vectors is cheaper in floats.
PLANE_X, PLANE_Z, PLANE_ORIGIN = (tuple(float(c) for c in v) for v in (
    PATH_X_AXIS, PATH_Z_AXIS, PATH_ORIGIN))


def to_path(x: float, y: float, z: float) -> tuple[float, float]:
    """A world vector's in-plane components (x, z) in path coordinates, in floats."""
    (x0, x1, x2), (z0, z1, z2) = PLANE_X, PLANE_Z
    return x * x0 + y * x1 + z * x2, x * z0 + y * z1 + z * z2


class ArmState(NamedTuple):
    """What the arm's encoders give, as physics publishes it every step: the joint state and
    the tool-tip pose (forward kinematics). A named tuple, not a frozen dataclass: one is
    written every millisecond."""

    q: np.ndarray  # (6,) [rad] joint angles
    qdot: np.ndarray  # (6,) [rad/s] joint velocities
    pos: np.ndarray  # (3,) [m] tool tip, world
    rot: np.ndarray  # (3, 3) tool axes as columns, world


@dataclass(frozen=True, slots=True)
class SlowTerms:
    """What osslow publishes; `jt_lam` and `grav` are what OsPPos.update reads."""

    q: np.ndarray  # (6,) [rad] where they were computed
    jac: np.ndarray  # (6, 6) tool-tip Jacobian, rows (v, w) in world
    lam: np.ndarray  # (6, 6) Lambda [kg], [kg m^2]
    jt_lam: np.ndarray  # (6, 6) J^T Lambda
    grav: np.ndarray  # (6,) [N m] gravity torques
    jinv: np.ndarray  # (6, 6) A^-1 J^T Lambda, J's dynamically consistent inverse


class ReferenceReader:
    """keys.REFERENCE, extrapolated from its write time to the reader's time.

    Before carttraj has written anything, the start reference (at t = 0) stands in."""

    def __init__(self, client: Client, start: tuple[np.ndarray, np.ndarray, np.ndarray]):
        self.client = client
        self.start = start

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(position [m], velocity [m/s], acceleration [m/s^2]) in path coordinates at t."""
        entry = self.client.entry(keys.REFERENCE)
        if entry is None:
            entry = Entry(keys.REFERENCE, self.start, 0.0, "start")
        return reference_at(entry, t)
