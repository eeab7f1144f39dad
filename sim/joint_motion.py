"""Joint-space control for when the arm is off its path: limit avoidance, hold, return.

The operational-space servo is the right law on the path, but a push beyond the motors can
leave the arm anywhere, the wrist even flipped through its singularity, where a Cartesian
law has no good way back. A protective stop therefore holds and returns in joint space:

- `JointLimitGuard` (sim/opspace.py), added to both servos' torque, keeps the joints off
  their stops.
- `JointServo`: PD on joint angles plus gravity and the friction feed-forward.
- `ReturnMove`: a straight line in joint space from where the push left the arm to where
  it was stopped, timed so that the tool never moves faster than the return speed and no
  joint faster than `JOINT_SPEED`, with smooth starts and ends.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from .model import TOOL_TIP_SITE, site_id, torque_limits
from .opspace import JointFriction, JointLimitGuard

JOINT_SPEED = 1.0  # [rad/s] the fastest a joint turns on the way back
RAMP = 0.2  # [s] the smooth start and end of the way back
SAMPLES = 64  # points along a return to find the tool's fastest moment


class JointServo:
    """tau = Kp e + Ki integral(e) + Kv (qd_d - qd) + g(q) + friction(qd_d) + guard, clamped,
    e = q_d - q.

    Gains per joint from its motor: the whole torque at `travel` of error, critically damped
    for the joint's own inertia (`tune`), and an integral that takes out the friction's
    steady error in a fraction of a second, clamped at 1.5 times the joint's friction."""

    def __init__(self, m: mujoco.MjModel, *, travel: float = 0.1, integral_time: float = 0.2,
                 dt: float = 0.001, friction: JointFriction | None = None,
                 guard: JointLimitGuard | None = None) -> None:
        limits = torque_limits(m)
        self.lo, self.hi = limits[:, 0].copy(), limits[:, 1].copy()
        self.kp = self.hi / travel
        self.kv = np.zeros_like(self.kp)
        self.ki_dt = self.kp / integral_time * dt
        self.friction = friction if friction is not None else JointFriction.of_model(m)
        self.guard = guard if guard is not None else JointLimitGuard.of_model(m)
        self.windup = 1.5 * self.friction.coulomb
        self.integral = np.zeros(m.nv)
        self.tau = np.zeros(m.nv)

    def tune(self, inertia: np.ndarray) -> None:
        """Critical damping for these joint inertias [kg m^2] (the mass matrix's diagonal)."""
        self.kv = 2.0 * np.sqrt(self.kp * inertia)

    def reset(self) -> None:
        """A new hold or move: forget the integral of the last one."""
        self.integral[:] = 0.0

    def update(self, q: np.ndarray, qdot: np.ndarray, q_d: np.ndarray, qd_d: np.ndarray,
               grav: np.ndarray) -> np.ndarray:
        tau = self.tau
        error = q_d - q
        self.integral += self.ki_dt * error
        np.clip(self.integral, -self.windup, self.windup, out=self.integral)
        tau[:] = self.kp * error + self.integral + self.kv * (qd_d - qdot) + grav
        tau += self.friction.torque(qd_d)
        self.guard.add_torque(q, qdot, tau)
        np.clip(tau, self.lo, self.hi, out=tau)
        return tau


class ReturnMove:
    """q(u) from `start` to `goal` along the joint-space line, u the time along the plan,
    timed by the tool: it travels its path at `tool_speed` (and no joint faster than
    `joint_speed`), with sinusoidal speed ramps of `ramp` seconds at both ends."""

    def __init__(self, m: mujoco.MjModel, start: np.ndarray, goal: np.ndarray, *,
                 tool_speed: float, joint_speed: float = JOINT_SPEED, ramp: float = RAMP,
                 site: str = TOOL_TIP_SITE) -> None:
        self.start, self.goal = start.copy(), goal.copy()
        self.delta = self.goal - self.start
        d = mujoco.MjData(m)
        sid = site_id(m, site)
        self._s = np.linspace(0.0, 1.0, SAMPLES + 1)
        points = np.empty((SAMPLES + 1, 3))
        for k, s in enumerate(self._s):
            d.qpos[:] = self.start + s * self.delta
            mujoco.mj_kinematics(m, d)
            points[k] = d.site_xpos[sid]
        steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
        # Each sample step may take no less than its tool length at tool_speed and its
        # joint travel at joint_speed: the tool's "length" is stretched where joints bind.
        joint_step = float(np.max(np.abs(self.delta))) / SAMPLES
        steps = np.maximum(steps, joint_step * tool_speed / joint_speed)
        self._length = np.concatenate([[0.0], np.cumsum(steps)])  # [m] along the way back
        total = float(self._length[-1])
        self.speed = tool_speed
        self.ramp = min(ramp, total / tool_speed) if total > 0.0 else 0.0
        self.duration = total / tool_speed + self.ramp if total > 0.0 else 0.0
        self._slope = np.diff(self._length) * SAMPLES  # d length / ds on each sample step

    def _travel(self, t: float) -> tuple[float, float]:
        """(distance along the way [m], its rate [m/s]) at plan time t."""
        u, ramp, v, total = t, self.ramp, self.speed, self.duration
        if u <= 0.0:
            return 0.0, 0.0
        if u >= total:
            return float(self._length[-1]), 0.0

        def ramped(x: float) -> float:  # distance covered in the first x seconds of a ramp
            return v * (0.5 * x - ramp / (2.0 * math.pi) * math.sin(math.pi * x / ramp))

        if u < ramp:
            return ramped(u), v * 0.5 * (1.0 - math.cos(math.pi * u / ramp))
        if u <= total - ramp:
            return ramped(ramp) + v * (u - ramp), v
        left = total - u
        return float(self._length[-1]) - ramped(left), \
            v * 0.5 * (1.0 - math.cos(math.pi * left / ramp))

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(joint angles [rad], joint velocities [rad/s]) at plan time t (0 at the start)."""
        distance, rate = self._travel(t)
        k = int(np.clip(np.searchsorted(self._length, distance, side="right") - 1, 0,
                        SAMPLES - 1))
        slope = self._slope[k]
        s = float(self._s[k] + (distance - self._length[k]) / slope) if slope > 0 else \
            float(self._s[k])
        s = min(max(s, 0.0), 1.0)
        return self.start + s * self.delta, (rate / slope if slope > 0 else 0.0) * self.delta
