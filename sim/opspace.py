"""Operational-space control of the tool tip (Voyles & Khosla 1994, section 4.2; Khatib 1987).

The law, eqs. (1)-(4) of the paper, on a 6-D task (tool-tip position and orientation):

    F'm = -kp (x - xd) - kv (xdot - xdot_d) + xddot_d     unit-inertia servo, eq. (1)
    Fm  = Lambda(x) F'm + p(x)                           eq. (2), Coriolis/centrifugal left out
    Lambda = (J A^-1 J^T)^-1                             eq. (3), kinetic-energy matrix
    tau = J^T Fm = (J^T Lambda) F'm + g(q)               eq. (4), clamped to the motor limits

with J^T p(x) = g(q) used directly: the joint gravity torques need no J^-T, so the gravity
term stays exact at and near singularities. Lambda is inverted with eigenvalue damping
(damped least squares), so it stays bounded when J loses rank.

The paper's arm was a real PUMA, whose joints have large Coulomb friction (26 N m on joint 1,
link side); the law above alone then lags the path by about 3 mm. Two additions, both
documented in docs/robot.md, make it track again:

    tau += c tanh(qd_ref / v_s) + b qd_ref,  qd_ref = J^-1 xdot_d    friction feed-forward
    F'm += -ki integral(x - xd) dt, each axis clamped to +-windup     integral term

The feed-forward cancels the friction the model expects along the reference motion; the
small integral term pulls the tool out of the stiction band where the reference stops or
turns, and absorbs a friction model that is off by a third. The integral holds still while
the wrist senses the operator (`OsPPos.hold_integral`) and while a torque is at its limit.

As in the paper the work is split three ways, each a small class with arrays allocated
once, communicating only through plain arrays (later: a blackboard):

- `OsSlow` ("osslow", ~100 Hz): q -> J, Lambda, J^T Lambda, g, J^-1.
- `Velos` ("velos", ~1 kHz): qdot and J -> low-pass filtered tool twist.
- `OsPPos` ("osppos", 1 kHz): pose, twist, target and the osslow arrays -> tau.

`OscLoop` wires the three to one MuJoCo simulation for tests and benches.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

from nudge.sim.dynamics import Dynamics, MujocoDynamics
from nudge.sim.model import TOOL_ROTATION, TOOL_TIP_SITE, OrientationError, site_id
from nudge.sim.wrist import WristSensor

# [N] a sensed external force above this holds the integral term still: it must not learn
# the operator's push as a friction error and throw the tool back when the push ends. The
# impulse detector's own release threshold, well above the sensor noise.
PUSH_SENSED = 1.5
LIMIT_MARGIN = math.radians(10.0)  # [rad] the zone before each joint stop where the guard acts


@dataclass
class OscTarget:
    """Desired tool-tip motion, world frame: what carttraj writes for osppos."""

    pos: np.ndarray = field(default_factory=lambda: np.zeros(3))  # [m]
    rot: np.ndarray = field(default_factory=lambda: TOOL_ROTATION.copy())  # 3x3
    vel: np.ndarray = field(default_factory=lambda: np.zeros(6))  # (v [m/s], w [rad/s])
    acc: np.ndarray = field(default_factory=lambda: np.zeros(6))  # [m/s^2], [rad/s^2]


class OsSlow:
    """osslow: the configuration-dependent terms J, Lambda, J^T Lambda and g at q."""

    def __init__(self, dynamics: Dynamics, *, damping: float = 1e-3) -> None:
        """damping [1/kg, rad^2/(kg m^2)]: eigenvalue floor of J A^-1 J^T when inverting."""
        n = dynamics.nv
        self.dynamics = dynamics
        self.damping = damping
        self.jac = np.zeros((6, n))
        self.mass = np.zeros((n, n))
        self.grav = np.zeros(n)
        self.lam = np.zeros((6, 6))  # Lambda [kg] (position) / [kg m^2] (orientation)
        self.jt_lam = np.zeros((n, 6))  # J^T Lambda, what the servo multiplies F'm with
        self.jinv = np.zeros((n, 6))  # A^-1 J^T Lambda: task twist -> joint velocities
        # x = A^-1 y by the dynamics' own factor of A, where it has one (MujocoDynamics)
        self._solve_mass = getattr(dynamics, "solve_mass", None)
        self._a_inv_j = np.zeros((6, n))  # (A^-1 J^T)^T: the rows of J, each through A^-1

    def update(self, q: np.ndarray) -> None:
        """Recompute every term at q [rad]."""
        self.dynamics.compute(q, self.jac, self.mass, self.grav)
        if self._solve_mass is not None:  # MuJoCo's factor of A, kept from `compute`
            self._solve_mass(self._a_inv_j, self.jac)
            a_inv_jt = self._a_inv_j.T
        else:
            a_inv_jt = np.linalg.solve(self.mass, self.jac.T)
        lam_inv = self.jac @ a_inv_jt
        w, v = np.linalg.eigh(lam_inv)
        # Damped inverse: w / (w^2 + eps^2) = 1/w away from singularities, -> 0 at them.
        w_inv = w / (w * w + self.damping**2)
        np.matmul(v * w_inv, v.T, out=self.lam)
        np.matmul(self.jac.T, self.lam, out=self.jt_lam)
        # The dynamically consistent inverse of J (= J^-1 for a square J of full rank, and
        # bounded near singularities because Lambda is): what the friction model reads.
        np.matmul(a_inv_jt, self.lam, out=self.jinv)


class Velos:
    """velos: tool twist J qdot through a first-order low-pass filter."""

    def __init__(self, *, cutoff_hz: float = 100.0, dt: float = 0.001) -> None:
        """cutoff_hz [Hz]: filter corner; dt [s]: the rate it is called at."""
        self.alpha = 1.0 - math.exp(-2.0 * math.pi * cutoff_hz * dt)
        self.twist = np.zeros(6)  # filtered (v [m/s], w [rad/s]), world frame
        self._raw = np.zeros(6)
        self._primed = False

    def reset(self, twist: np.ndarray | None = None) -> None:
        """Restart the filter at `twist` (zero if None)."""
        self.twist = np.zeros(6) if twist is None else np.array(twist, dtype=float)
        self._primed = twist is not None

    def update(self, qvel: np.ndarray, jac: np.ndarray) -> np.ndarray:
        """New sample from qvel [rad/s] and the (quasi-static) Jacobian; returns the twist,
        a new array that the filter never writes to again (a blackboard may keep it)."""
        raw = self._raw
        mujoco.mju_mulMatVec(raw, jac, qvel)  # J qdot: half numpy's call cost
        if not self._primed:
            self.twist = raw.copy()
            self._primed = True
        else:
            self.twist = self.twist + self.alpha * (raw - self.twist)
        return self.twist


@dataclass(frozen=True, eq=False)
class JointFriction:
    """The controller's model of the joints' friction, cancelled along the reference motion.

    Coulomb c tanh(qd / smoothing) plus viscous b qd, evaluated at the joint velocities the
    reference asks for (J^-1 times its twist), not the measured ones: a sign taken from a
    measured velocity near zero chatters and feeds a stick-slip limit cycle."""

    coulomb: np.ndarray  # (nv,) [N m], link side
    viscous: np.ndarray  # (nv,) [N m s/rad], link side
    smoothing: float = 0.005  # [rad/s] below this joint speed the Coulomb term fades out

    @classmethod
    def of_model(cls, m: mujoco.MjModel, *, scale: float = 1.0) -> JointFriction:
        """The friction the MJCF gives the plant (frictionloss, damping), times `scale`."""
        return cls(scale * m.dof_frictionloss.copy(), scale * m.dof_damping.copy())

    def torque(self, qdot: np.ndarray) -> np.ndarray:
        """[N m] the friction torque to add at joint velocities qdot [rad/s]."""
        return self.coulomb * np.tanh(qdot / self.smoothing) + self.viscous * qdot

    def add_torque(self, qdot: np.ndarray, tau: np.ndarray, scratch: np.ndarray) -> None:
        """tau += torque(qdot), in place, for the 1 kHz servo (scratch: any (nv,) array)."""
        np.multiply(qdot, 1.0 / self.smoothing, out=scratch)
        np.tanh(scratch, out=scratch)
        scratch *= self.coulomb
        tau += scratch
        np.multiply(qdot, self.viscous, out=scratch)
        tau += scratch


@dataclass(frozen=True, eq=False)
class JointLimitGuard:
    """Joint-limit avoidance: inside `margin` of a joint's range a spring pushes the joint
    back and a damper brakes its motion toward the limit, with the whole motor torque
    half-way into the zone. Added to the servo's torque before the clamp, so the mechanical
    stops (the MJCF's ranges) are met only by a push the motors cannot resist."""

    low: np.ndarray  # (nv,) [rad]
    high: np.ndarray  # (nv,) [rad]
    stiffness: np.ndarray  # (nv,) [N m/rad]
    damping: np.ndarray  # (nv,) [N m s/rad]
    margin: float = LIMIT_MARGIN

    @classmethod
    def of_model(cls, m: mujoco.MjModel, *, margin: float = LIMIT_MARGIN) -> JointLimitGuard:
        """Full motor torque half-way into the zone; a damper of 50 ms at that stiffness."""
        stiffness = m.jnt_actfrcrange[:, 1] / (0.5 * margin)
        return cls(m.jnt_range[:, 0].copy(), m.jnt_range[:, 1].copy(), stiffness,
                   0.05 * stiffness, margin)

    def __post_init__(self) -> None:
        # the zones' inner edges as floats: the usual check is six comparisons, no numpy
        object.__setattr__(self, "_edges", tuple(zip(
            (self.low + self.margin).tolist(), (self.high - self.margin).tolist(),
            strict=True)))

    def add_torque(self, q: np.ndarray, qdot: np.ndarray, tau: np.ndarray) -> bool:
        """tau += the guard's torque at (q, qdot), in place; whether any joint is in a zone."""
        for angle, (low_edge, high_edge) in zip(q.tolist(), self._edges):  # noqa: B905
            if angle < low_edge or angle > high_edge:
                break
        else:
            return False  # the usual case at 1 kHz: nothing to add
        near_low = self.low + self.margin - q  # > 0 inside the lower zone
        near_high = q - (self.high - self.margin)  # > 0 inside the upper zone
        low, high = near_low > 0.0, near_high > 0.0
        push = self.stiffness * (np.where(low, near_low, 0.0) - np.where(high, near_high, 0.0))
        toward = (low & (qdot < 0.0)) | (high & (qdot > 0.0))
        tau += push - np.where(toward, self.damping * qdot, 0.0)
        return True


class OsPPos:
    """osppos: the 1 kHz servo, eqs. (1), (2), (4), torques clamped to the motor limits."""

    def __init__(
        self,
        torque_limits: np.ndarray,
        *,
        kp: float = 1600.0,
        kv: float = 80.0,
        kp_rot: float = 400.0,
        kv_rot: float = 40.0,
        feedforward: bool = True,
        friction: JointFriction | None = None,
        ki: float = 12000.0,
        ki_rot: float = 1500.0,
        windup: float = 2.0,
        windup_rot: float = 3.0,
        guard: JointLimitGuard | None = None,
        dt: float = 0.001,
    ) -> None:
        """Gains of the unit-inertia servo, i.e. per unit of Lambda:

        kp [N/m per kg = 1/s^2], kv [N s/m per kg = 1/s] for the position;
        kp_rot [N m/rad per kg m^2 = 1/s^2], kv_rot [1/s] for the orientation.
        kp = 1600, kv = 80 alone is a critically damped 40 rad/s (6.4 Hz) loop; with the
        default ki the position poles are -54.8 and -12.6 +- 7.8j rad/s.
        torque_limits: (nv, 2) [N m]; feedforward adds the target acceleration to F'm;
        friction: the model whose torque is added along the reference (None: none; the
        model comes from the arm's MJCF, `JointFriction.of_model(m)`);
        ki [1/s^3], ki_rot [1/s^3]: integral gains on the pose error, per unit of Lambda;
        windup [m/s^2], windup_rot [rad/s^2]: the most the integral term may add to F'm per
        axis, so that it can pull the tool out of the stiction band and absorb a friction
        model that is off by a third, but cannot store a corner's lag and overshoot with it;
        guard: joint-limit avoidance, added when `update` is given the joint state (None:
        none; the arm's is `JointLimitGuard.of_model(m)`);
        dt [s]: the period `update` is called at (for the integral).
        """
        self.kp, self.kv, self.kp_rot, self.kv_rot = kp, kv, kp_rot, kv_rot
        self._minus_kp = -np.array(3 * [kp] + 3 * [kp_rot])  # per axis: one numpy call, not two
        self._kv = np.array(3 * [kv] + 3 * [kv_rot])
        self.feedforward = feedforward
        self.friction = friction
        self.guard = guard
        self._integrate = bool(ki or ki_rot)
        self._ki_dt = np.array(3 * [ki * dt] + 3 * [ki_rot * dt])
        self._windup = np.array(3 * [windup] + 3 * [windup_rot])
        self._windup_low = -self._windup
        self.integral = np.zeros(6)  # [m/s^2], [rad/s^2] ki times the pose error's integral
        self.hold_integral = False  # set while the operator pushes (see PUSH_SENSED)
        self._saturated_last = False  # anti-windup: no integration after a clamped command
        self.saturated_ticks = 0  # how many commands hit a motor limit so far
        self._qdot_ref = np.zeros(len(torque_limits))
        self._scratch = np.zeros(len(torque_limits))
        self.lo = np.ascontiguousarray(torque_limits[:, 0])
        self.hi = np.ascontiguousarray(torque_limits[:, 1])
        self.force = np.zeros(6)  # F'm, unit-inertia command
        self.tau = np.zeros(len(self.lo))  # [N m]
        self._err = np.zeros(6)  # the pose error, and views of its halves, bound once
        self._err_pos = self._err[:3]
        self._rot_error = OrientationError(out=self._err[3:])  # writes the orientation half
        self._derr = np.zeros(6)

    def update(
        self, pos: np.ndarray, rot: np.ndarray, twist: np.ndarray, target: OscTarget, slow: OsSlow,
        q: np.ndarray | None = None, qdot: np.ndarray | None = None,
    ) -> np.ndarray:
        """Torques [N m] from tool pose (pos [m], rot 3x3), filtered twist and the target;
        with the joint state (q [rad], qdot [rad/s]) the guard keeps the joints in range."""
        f, e = self.force, self._err
        np.subtract(pos, target.pos, out=self._err_pos)
        self._rot_error(rot, target.rot)  # into e[3:]
        integrate = self._integrate and not (self.hold_integral or self._saturated_last)
        if integrate:  # np.minimum and np.maximum: np.clip costs 4x more on 6 numbers
            i = self.integral
            np.multiply(e, self._ki_dt, out=self._derr)
            i += self._derr
            np.minimum(i, self._windup, out=i)
            np.maximum(i, self._windup_low, out=i)
        e *= self._minus_kp
        if self._integrate:
            e -= self.integral  # the PID form of eq. (1)
        np.subtract(twist, target.vel, out=self._derr)
        self._derr *= self._kv
        np.subtract(e, self._derr, out=f)  # eq. (1)
        if self.feedforward:
            f += target.acc
        # (6x6 products in MuJoCo's mju_mulMatVec: half numpy's call cost; it sums in its
        # own order, so the last bit of a torque may differ from numpy's)
        mujoco.mju_mulMatVec(self.tau, slow.jt_lam, f)  # eqs. (2) and (4): J^T Lambda F'm ...
        self.tau += slow.grav  # ... + J^T p(x) = g(q)
        if self.friction is not None:
            mujoco.mju_mulMatVec(self._qdot_ref, slow.jinv, target.vel)
            self.friction.add_torque(self._qdot_ref, self.tau, self._scratch)
        tau = self.tau
        if self.guard is not None and q is not None:
            self.guard.add_torque(q, qdot, tau)
        unclamped = tau.tolist()  # compared as lists: (a != b).any() costs 6x more
        np.minimum(tau, self.hi, out=tau)
        np.maximum(tau, self.lo, out=tau)
        self._saturated_last = saturated = tau.tolist() != unclamped
        self.saturated_ticks += saturated
        return tau

    @property
    def saturated(self) -> bool:
        """Whether the last command hit a motor limit."""
        return self._saturated_last


class OscLoop:
    """The three parts on one MuJoCo simulation: osppos and velos every step, osslow every
    `slow_every` steps. Use `step` in place of `mujoco.mj_step`."""

    def __init__(
        self,
        m: mujoco.MjModel,
        d: mujoco.MjData,
        *,
        slow_every: int = 10,
        dynamics: Dynamics | None = None,
        site: str = TOOL_TIP_SITE,
        kp: float = 1600.0,
        kv: float = 80.0,
        kp_rot: float = 400.0,
        kv_rot: float = 40.0,
        velocity_cutoff_hz: float = 100.0,
        compensate_friction: bool = True,
        **servo,
    ) -> None:
        """Gains as in `OsPPos` ([1/s^2], [1/s]); slow_every [steps]; cutoff [Hz];
        compensate_friction: cancel the model's joint friction along the reference (unless
        `servo` gives a `friction` of its own); servo: more `OsPPos` settings (friction, ki,
        ki_rot, windup, windup_rot, feedforward). The wrist sensor's estimate holds the
        integral term still while something pushes the tool, as on the MuJoCo backend."""
        self.m, self.d = m, d
        self.site = site_id(m, site)
        self.slow_every = slow_every
        self.slow = OsSlow(MujocoDynamics(m, site=site) if dynamics is None else dynamics)
        self.velos = Velos(cutoff_hz=velocity_cutoff_hz, dt=m.opt.timestep)
        servo.setdefault("friction", JointFriction.of_model(m) if compensate_friction else None)
        servo.setdefault("guard", JointLimitGuard.of_model(m))
        self.servo = OsPPos(m.jnt_actfrcrange, kp=kp, kv=kv, kp_rot=kp_rot, kv_rot=kv_rot,
                            dt=m.opt.timestep, **servo)
        self.wrist = WristSensor(m)
        self.target = OscTarget()
        self.pos = np.zeros(3)
        self.rot = np.zeros((3, 3))
        self._count = 0

    def hold_current_pose(self) -> None:
        """Target the tool tip's present pose, at rest; prime the slow terms and the filter."""
        mujoco.mj_forward(self.m, self.d)
        self.target.pos[:] = self.d.site_xpos[self.site]
        self.target.rot[:] = self.d.site_xmat[self.site].reshape(3, 3)
        self.target.vel[:] = 0.0
        self.target.acc[:] = 0.0
        self.slow.update(self.d.qpos)
        self.velos.reset()
        self.servo.integral[:] = 0.0
        self.servo.hold_integral = False
        self._count = 0

    def step(self) -> None:
        """One control period + one physics step (mj_step1, control, mj_step2)."""
        m, d = self.m, self.d
        mujoco.mj_step1(m, d)  # kinematics of the current q: the robot's sensor readings
        if self._count % self.slow_every == 0:
            self.slow.update(d.qpos)
        self._count += 1
        self.pos[:] = d.site_xpos[self.site]
        self.rot[:] = d.site_xmat[self.site].reshape(3, 3)
        twist = self.velos.update(d.qvel, self.slow.jac)
        d.ctrl[:] = self.servo.update(self.pos, self.rot, twist, self.target, self.slow,
                                      d.qpos, d.qvel)
        mujoco.mj_step2(m, d)
        # The sensor describes the step just taken (read before the next mj_step1).
        # Held unless the reading says nobody pushes (a NaN reading says nothing).
        self.servo.hold_integral = not np.linalg.norm(self.wrist.update(d)) <= PUSH_SENSED
