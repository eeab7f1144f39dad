"""The arm's controller agents: `osslow` (J, Lambda and g, at 100 Hz), `velos` (the filtered
tool twist) and `osppos` (the servo law, the joints' friction and limits, and the protective
stop), as in Voyles & Khosla 1994, section 4.2."""

from __future__ import annotations

import math

import mujoco
import numpy as np

from nudge.runtime import keys
from nudge.runtime.blackboard import Blackboard
from nudge.runtime.sensor_health import DROPOUT_PERIODS

from .arm_board import (
    ARM_FAULTS,
    ARM_STATE,
    ARM_TORQUE,
    OS_SLOW,
    OS_VELOCITY,
    PLANE_ORIGIN,
    PLANE_X,
    PLANE_Z,
    SERVO_PERIOD,
    SLOW_PERIOD,
    ArmState,
    ReferenceReader,
    SlowTerms,
    to_path,
)
from .dynamics import MujocoDynamics
from .joint_motion import JointServo, ReturnMove
from .model import TOOL_ROTATION, path_to_world, solve_ik, torque_limits
from .opspace import PUSH_SENSED, JointFriction, JointLimitGuard, OscTarget, OsPPos, OsSlow, Velos
from .protective import Mode, ProtectiveLimits, ProtectiveStop

# Back on the path, the path servo takes over: the tool this close to the goal [m] and
# every joint this close [rad]; the path servo's stiffness takes out the rest at well under
# the return speed (40 rad/s times 5 mm is 0.2 m/s at the very start).
RESUME_DISTANCE = 0.005
RESUME_JOINT_ERROR = 0.02
# the way back is planned this much under the return speed: the servo lags the plan and
# catches up, and the tool must not pass the limit doing so
RETURN_MARGIN = 0.9
AT_REST = 0.05  # [rad/s] no joint faster than this: the arm has come to rest
COASTING = 0.5  # [rad/s] a joint faster than this after the push is braked before the hold
RETURN_LAG = 0.01  # [m] a tool this far behind its way back makes the plan wait for it
VELOCITY_CUTOFF = 100.0  # [Hz] velos first-order low-pass corner


class OsSlowAgent:
    """osslow: J, Lambda, J^T Lambda and g at the latest q, on its own MjData."""

    name = "osslow"

    def __init__(self, m: mujoco.MjModel, board: Blackboard, *, period: float = SLOW_PERIOD):
        self.period = period
        self.client = board.client(self.name, reads=[ARM_STATE], writes=[OS_SLOW])
        self.slow = OsSlow(MujocoDynamics(m))

    def tick(self, t: float) -> None:
        state = self.client.get(ARM_STATE)
        if state is None:
            return
        q = state.q
        s = self.slow
        s.update(q)
        self.client.set(OS_SLOW, SlowTerms(q, s.jac.copy(), s.lam.copy(), s.jt_lam.copy(),
                                           s.grav.copy(), s.jinv.copy()))


class VelosAgent:
    """velos: filtered tool twist from the joint velocities and the latest J."""

    name = "velos"

    def __init__(self, board: Blackboard, *, period: float = SERVO_PERIOD,
                 cutoff_hz: float = VELOCITY_CUTOFF):
        """cutoff_hz [Hz]: corner of the first-order filter, for calls every `period` [s]."""
        self.period = period
        self.client = board.client(self.name, reads=[ARM_STATE, OS_SLOW],
                                   writes=[OS_VELOCITY, keys.EE_VELOCITY])
        self.velos = Velos(cutoff_hz=cutoff_hz, dt=period)

    def tick(self, t: float) -> None:
        state, slow = self.client.get(ARM_STATE), self.client.get(OS_SLOW)
        if state is None or slow is None:
            return
        twist = self.velos.update(state.qdot, slow.jac)  # a new array: published as it is
        self.client.set(OS_VELOCITY, twist)
        vx, vy, vz, *_ = twist.tolist()
        self.client.set(keys.EE_VELOCITY, np.array(to_path(vx, vy, vz)))


class OsPPosAgent:
    """osppos: the servo, tau = J^T (Lambda F' + p), tool orientation held at TOOL_ROTATION,
    with the joints' friction compensated (feed-forward from the MJCF's model and an integral
    term that holds still while the wrist senses the operator's push), the joints kept off
    their stops, and a protective stop (sim/protective.py): pushed too hard, too far from the
    path, or after a non-finite step, it holds compliant in joint space where the push leaves
    it, and once let go returns to where it stopped, in joint space, at the return speed."""

    name = "osppos"

    def __init__(self, m: mujoco.MjModel, board: Blackboard,
                 start: tuple[np.ndarray, np.ndarray, np.ndarray], *,
                 period: float = SERVO_PERIOD, limits: ProtectiveLimits | None = None,
                 **gains):
        """gains: `OsPPos` settings: kp, kv [1/s^2, 1/s], kp_rot, kv_rot (per unit of
        Lambda), ki, ki_rot, windup, windup_rot, feedforward, friction (a `JointFriction`,
        default the MJCF's; None for the paper's law alone) and guard (a `JointLimitGuard`,
        default the MJCF's ranges; None for none); limits: the protective stop's."""
        self.m = m
        self.period = period
        self.client = board.client(
            self.name, reads=[keys.REFERENCE, ARM_STATE, OS_VELOCITY, OS_SLOW, keys.WRENCH,
                              ARM_FAULTS],
            writes=[ARM_TORQUE, keys.HALT])
        self.reference = ReferenceReader(self.client, start)
        self.stale = DROPOUT_PERIODS * m.opt.timestep  # [s] an older wrench is no reading
        gains.setdefault("friction", JointFriction.of_model(m))
        gains.setdefault("guard", JointLimitGuard.of_model(m))
        self.servo = OsPPos(torque_limits(m), dt=period, **gains)
        held = TOOL_ROTATION.copy()
        held.setflags(write=False)  # constant: the servo may keep its quaternion
        self.target = OscTarget(rot=held)
        self.protective = ProtectiveStop(self.client.emit, limits)
        self.joint = JointServo(m, friction=self.servo.friction, guard=self.servo.guard)
        self._faults_seen = 0
        self._stop_q: np.ndarray | None = None  # where the stop found the arm
        self._hold_q: np.ndarray | None = None  # where the arm is held while stopped
        self._move: ReturnMove | None = None
        self._move_t = 0.0  # [s] how far along its plan the way back is

    def tick(self, t: float) -> None:
        state = self.client.get(ARM_STATE)
        twist, slow = self.client.get(OS_VELOCITY), self.client.get(OS_SLOW)
        if state is None or twist is None or slow is None:
            return
        q, qdot = state.q, state.qdot
        # The sensed force, from a valid reading only: a NaN or inf (hypot is then NaN or
        # inf) or a stale wrench (a dropout) is no force; preprocessing logs the fault.
        # Two floats: no numpy at 1 kHz.
        entry = self.client.entry(keys.WRENCH)
        force = math.hypot(entry.value[0], entry.value[1]) \
            if entry is not None and t - entry.t <= self.stale else math.nan
        valid = math.isfinite(force)
        # Integrate only on a valid reading that says nobody pushes: an invalid one could
        # hide a push, which the integral must not learn.
        self.servo.hold_integral = entry is not None and not (valid and force <= PUSH_SENSED)
        if not valid:
            force = math.nan  # unknown: the stop may not take it for a release (protective.py)
        (px, pz), (vx, vz), (ax, az) = self.reference.at(t)
        target = self.target
        # world = origin + x * x_axis + z * z_axis, in floats (numpy costs more on 3-vectors)
        (x0, x1, x2), (z0, z1, z2), (o0, o1, o2) = PLANE_X, PLANE_Z, PLANE_ORIGIN
        tp, tv, ta = target.pos, target.vel, target.acc
        tp[0], tp[1], tp[2] = o0 + px * x0 + pz * z0, o1 + px * x1 + pz * z1, o2 + px * x2 + pz * z2
        tv[0], tv[1], tv[2] = vx * x0 + vz * z0, vx * x1 + vz * z1, vx * x2 + vz * z2
        ta[0], ta[1], ta[2] = ax * x0 + az * z0, ax * x1 + az * z1, ax * x2 + az * z2
        supervisor = self.protective
        faults = self.client.get(ARM_FAULTS)
        if faults is not None and faults != self._faults_seen:  # physics undid a step
            self._faults_seen = faults
            supervisor.stop(t, "non-finite state", force=math.nan, error=math.nan,
                            tool=self._tool(state.pos))
        if supervisor.mode is Mode.RUNNING:
            (x, y, z), (tx, ty, tz) = state.pos.tolist(), tp.tolist()
            error = math.sqrt((x - tx) ** 2 + (y - ty) ** 2 + (z - tz) ** 2)
            if supervisor.update(t, force, error, (px, pz)) is Mode.RUNNING:
                tau = self.servo.update(state.pos, state.rot, twist, target, slow, q, qdot)
                self.client.set(ARM_TORQUE, tau.copy())
                return
        self.client.set(ARM_TORQUE, self._protective_torque(t, force, state, q, qdot,
                                                            slow).copy())

    def _tool(self, pos: np.ndarray) -> tuple[float, float]:
        x, y, z = pos.tolist()
        return to_path(x - PLANE_ORIGIN[0], y - PLANE_ORIGIN[1], z - PLANE_ORIGIN[2])

    def _protective_torque(self, t: float, force: float, state: ArmState, q: np.ndarray,
                           qdot: np.ndarray, slow: SlowTerms) -> np.ndarray:
        """Stopped: hold where the push leaves the arm; returning: the way back; resumed:
        the path servo again from the next tick."""
        supervisor = self.protective
        if self._stop_q is None:  # the first tick of this stop
            self._stop_q = q.copy()
            self.joint.reset()
            self.client.set(keys.HALT, True)
            self.servo.integral[:] = 0.0  # it learnt the path's friction, not this
        if supervisor.mode is Mode.STOPPED:
            self._move = None
            moving = float(np.abs(qdot).max()) > AT_REST
            if supervisor.update(t, force, 0.0, self._tool(state.pos),
                                 at_rest=not moving) is Mode.STOPPED:
                if not supervisor.released:  # pushed: resist, within the motors' torque
                    self._hold_q = self._stop_q
                elif self._hold_q is None or self._hold_q is self._stop_q \
                        or float(np.abs(qdot).max()) > COASTING:
                    # let go: hold where the push left the arm, not springing back at the
                    # person; an arm still coasting from a blow is braked, then held
                    self._hold_q = q.copy()
                return self.joint.update(q, qdot, self._hold_q, np.zeros_like(q), slow.grav)
        if self._move is None:  # the way back: to where the stop found the arm
            self.joint.reset()
            self._move = ReturnMove(self.m, q, self._goal(t),
                                    tool_speed=RETURN_MARGIN * supervisor.limits.return_speed)
            self._move_t = 0.0
        q_d, qd_d = self._move.at(self._move_t)
        error = float(np.linalg.norm(slow.jac[:3] @ (q_d - q)))
        # The plan slows down for an arm that lags it (a heavy load, a joint at its torque),
        # to a quarter of its pace at 5 cm: it does not run away from the arm, and a lag is
        # never a reason to stop again.
        pace = 1.0 if error <= RETURN_LAG else max(0.25, 1.0 - (error - RETURN_LAG) / 0.04)
        self._move_t += pace * self.period
        mode = supervisor.update(t, force, 0.0, self._tool(state.pos))
        if mode is Mode.STOPPED:  # pushed again on the way back: resist from here
            self._stop_q, self._move = q.copy(), None
            self._hold_q = self._stop_q
            return self.joint.update(q, qdot, self._hold_q, np.zeros_like(q), slow.grav)
        if self._move_t >= self._move.duration and error < RESUME_DISTANCE \
                and float(np.abs(q_d - q).max()) < RESUME_JOINT_ERROR:
            supervisor.resumed(t)
            self.client.set(keys.HALT, False)
            self._stop_q = self._hold_q = self._move = None
        return self.joint.update(q, qdot, q_d, pace * qd_d, slow.grav)

    def _goal(self, t: float) -> np.ndarray:
        """The joint angles that put the tool on the halted reference in the arm's
        configuration before the stop (the push may have flipped the wrist)."""
        (px, pz), _, _ = self.reference.at(t)
        try:
            return solve_ik(self.m, path_to_world(np.array([px, pz])), rot=TOOL_ROTATION,
                            q0=self._stop_q)
        except ValueError:
            return self._stop_q.copy()
