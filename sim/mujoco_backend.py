"""The MuJoCo backend: the PUMA 560 and its operational-space controller as blackboard agents.

As in the paper (Voyles & Khosla 1994, section 4.2) the robot is a small network of its own:
four agents, each with its own blackboard client, each a periodic task of the scheduler, not
synchronised with one another. They exchange only blackboard values (frozen records or
fresh arrays that the writer never touches again):

| agent | period | reads | writes |
|---|---|---|---|
| `physics` | 1 ms | arm.torque, reference* | arm.state, ee.position, wrench |
| `velos` | 1 ms | arm.state, os.slow | os.velocity, ee.velocity |
| `osslow` | 10 ms | arm.state | os.slow |
| `osppos` | 1 ms | reference, arm.state, os.velocity, os.slow, wrench | arm.torque |

(* physics reads the reference only for the trace's `.reference`; its period is the timestep.)
`arm.state` is the joint state and the tool-tip pose in one record (`ArmState`): the three
agents that read it read it whole, so one write a step serves them.

`physics` is the robot and its sensors: it applies the latest torque and the operator's
force (at the tool, so the wrist sensor feels it), steps MuJoCo, and publishes the joint
state, the tool-tip pose (the forward kinematics the arm's encoders give) and the wrist
sensor's estimate of the external force (tool gravity and inertia removed) plus seeded
Gaussian noise. Its tick at time t advances the world to t (one 1 ms step normally; with
scheduler jitter as many steps as it takes), so what it writes at t is the state at t.

Ties: `tasks()` lists physics, velos, osslow, osppos. All four have phase 0, so they are due
at the same instants and run in that order: the controller always sees the state the
physics has just produced, and the torque osppos writes at t is the one applied over
[t, t + 1 ms]. (osslow's instants are sums of 0.01 s, the others' sums of 0.001 s: they
differ in the last bits, so osslow mostly runs just before physics or just after osppos of
"its" millisecond, rarely between velos and osppos: the law takes J as quasi-static.) Velos
filters with the latest J osslow wrote, up to 10 ms old (quasi-static, as the paper says);
carttraj runs at its own phase, so osppos extrapolates the reference from
the time it was written to its own time with the reference's velocity and acceleration.

The arm starts on the path: the reference at t = 0 is solved by IK (orientation held), the
joints start at the reference velocity (J^-1 of the reference twist), and every agent primes
its output at construction, so the first physics step already has a proper torque.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import NamedTuple

import mujoco
import numpy as np

from nudge.runtime import keys
from nudge.runtime.blackboard import Blackboard, Client, Entry
from nudge.runtime.network import Network
from nudge.runtime.reference import reference_at
from nudge.runtime.sensor_health import DROPOUT_PERIODS, SensorSpec

from .dynamics import MujocoDynamics
from .hand import Hand
from .joint_motion import JointServo, ReturnMove
from .model import (
    HOME_Q,
    PATH_ORIGIN,
    PATH_X_AXIS,
    PATH_Z_AXIS,
    TOOL_ROTATION,
    TOOL_TIP_SITE,
    load_model,
    path_to_world,
    reset_to,
    site_id,
    solve_ik,
    torque_limits,
)
from .opspace import (
    PUSH_SENSED,
    JointFriction,
    JointLimitGuard,
    OscTarget,
    OsPPos,
    OsSlow,
    Velos,
)
from .protective import Mode, ProtectiveLimits, ProtectiveStop
from .sensor_faults import WRIST_RANGE, Fault, SensorFaults
from .wrist import WristSensor, apply_tool_force

ARM_STATE = "arm.state"  # ArmState: joint angles and velocities, tool-tip pose
ARM_TORQUE = "arm.torque"  # commanded joint torques [N m], (6,), already clamped
ARM_FAULTS = "arm.faults"  # how many times the physics had to undo a non-finite step
OS_SLOW = "os.slow"  # SlowTerms: J, Lambda, J^T Lambda, g at some recent q
OS_VELOCITY = "os.velocity"  # filtered tool twist (v [m/s], w [rad/s]), world, (6,)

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
SLOW_PERIOD = 0.01  # [s] osslow, 100 Hz
_BAD_QPOS, _BAD_QVEL, _BAD_QACC = (int(w) for w in (
    mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADQACC))
_SITE, _BODY = mujoco.mjtObj.mjOBJ_SITE, mujoco.mjtObj.mjOBJ_BODY
SERVO_PERIOD = 0.001  # [s] osppos and velos, 1 kHz
NOISE_CHUNK = 2048  # wrench noise values drawn at a time (two a step)
VELOCITY_CUTOFF = 100.0  # [Hz] velos first-order low-pass corner

# Path plane axes as columns: world = PATH_ORIGIN + AXES @ p_xz; `_to_path` goes back.
AXES = np.stack([PATH_X_AXIS, PATH_Z_AXIS], axis=1)
_X_AXIS, _Z_AXIS, _ORIGIN = (tuple(float(c) for c in v) for v in (PATH_X_AXIS, PATH_Z_AXIS,
                                                                  PATH_ORIGIN))


def _to_path(x: float, y: float, z: float) -> tuple[float, float]:
    """A world vector's in-plane components (x, z) in path coordinates, in floats."""
    (x0, x1, x2), (z0, z1, z2) = _X_AXIS, _Z_AXIS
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


class ForceWrist(WristSensor):
    """The wrist sensor's external-force estimate alone, bound to one MjData, for 1 kHz.

    The same equation as `WristSensor.update`, F_ext = m (a_c - g) - f, without the torque
    half, which nothing downstream reads, in MuJoCo's 3-vector functions: about 2 us a call
    against 9 us (tests/sim/test_sim_backend.py checks that the two agree)."""

    def __init__(self, m: mujoco.MjModel, d: mujoco.MjData) -> None:
        super().__init__(m)
        self.d = d
        self._raw = d.sensordata[self._fadr : self._fadr + 3]  # views into d: bound once
        self._rot = d.site_xmat[self.site]
        self._lin_acc = self._acc[3:]

    def update_force(self) -> np.ndarray:
        """External force [N] on the tool, world frame (also `self.force`)."""
        mujoco.mju_mulMatVec3(self._f, self._rot, self._raw)
        mujoco.mj_objectAcceleration(self.m, self.d, _BODY, self.body, self._acc, 0)
        mujoco.mju_scl3(self.force, self._lin_acc, self.mass)
        mujoco.mju_subFrom3(self.force, self._f)
        return self.force


class PhysicsAgent:
    """The arm and its sensors: torque and operator force in, joint state and wrench out."""

    name = "physics"

    def __init__(self, m: mujoco.MjModel, d: mujoco.MjData, board: Blackboard,
                 operator: Hand,
                 start: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None, *,
                 seed: int = 0, noise: float = 0.0, faults: Sequence[Fault] = ()):
        """start: the reference at t = 0 (path coordinates), until carttraj writes one;
        noise [N]: standard deviation of the Gaussian noise on each wrench axis; faults:
        lies the published wrench tells (the arm still feels the operator's force)."""
        self.m, self.d = m, d
        self.period = m.opt.timestep  # [s]
        self.operator = operator
        self.noise = noise
        self.rng = np.random.default_rng(seed)
        self.client = board.client(self.name, reads=[ARM_TORQUE, keys.REFERENCE], writes=[
            ARM_STATE, keys.EE_POSITION, keys.WRENCH, ARM_FAULTS])
        self.reference_reader = None if start is None else ReferenceReader(self.client, start)
        self.sensor = ForceWrist(m, d)
        self.site = site_id(m, TOOL_TIP_SITE)
        self.steps = 0  # physics steps taken; the state is at time steps * period
        self._tip = (0.0, 0.0, 0.0, 0.0)  # tool tip (x, z) [m], (vx, vz) [m/s], path coords
        self.applied = (0.0, 0.0)  # [N] operator force over the last step, path coordinates
        self._wrench = (0.0, 0.0)  # [N] the sensor's last estimate + noise (before faults)
        self._noise_drawn: list[float] = []
        self._noise_next = 0
        # What the wrist sensor's maker would state, for preprocessing's health check. The
        # estimate alone is exact to rounding, so only added noise makes it a noisy sensor.
        self.sensor_spec = SensorSpec(range=WRIST_RANGE, period=self.period, noise=noise)
        self.faults = SensorFaults(faults, self.sensor_spec) if faults else None
        self.external = np.zeros(6)  # [N, N m] extra force/torque on the tool (the viewer's)
        self.external_enabled = False  # set by whoever writes `external` (nudge live)
        # A person's in-plane force (fx, fz) [N] as a function of time, added to the
        # script's every step (nudge live's arrow keys); None: nobody.
        self.person: Callable[[float], tuple[float, float]] | None = None
        self._twist = np.zeros(6)
        # views into d, bound once (each attribute access of MjData makes a new one)
        self._qpos, self._qvel, self._ctrl = d.qpos, d.qvel, d.ctrl
        self._tip_pos = d.site_xpos[self.site]
        self._tip_rot = d.site_xmat[self.site].reshape(3, 3)
        self._tip_vel = self._twist[3:]
        self._force = np.zeros(3)
        self._pushed = True  # clear xfrc_applied on the first step
        self.diverged = 0  # non-finite steps undone (see `_undo_if_diverged`)
        self._good_q = d.qpos.copy()
        mujoco.mj_forward(m, d)
        self._read_tip()

    @property
    def time(self) -> float:
        """[s] the simulated time of the state in `d`."""
        return self.steps * self.period

    @property
    def reference(self) -> np.ndarray:
        """[m] the reference position at `time` (path coordinates), for the trace."""
        if self.reference_reader is None:
            return np.full(2, np.nan)
        return self.reference_reader.at(self.time)[0]

    @property
    def position(self) -> np.ndarray:
        """[m] tool tip, path coordinates, at `time` (a new array)."""
        return np.array(self._tip[:2])

    @property
    def velocity(self) -> np.ndarray:
        """[m/s] its true (unfiltered) in-plane velocity (a new array)."""
        return np.array(self._tip[2:])

    @property
    def wrench(self) -> np.ndarray:
        """[N] the sensor's last estimate + noise, before faults (a new array)."""
        return np.array(self._wrench)

    def _read_tip(self) -> None:
        """Tip position and true velocity from the present kinematics (after mj_step1)."""
        x, y, z = self._tip_pos.tolist()  # floats: cheaper than numpy for 3
        mujoco.mj_objectVelocity(self.m, self.d, _SITE, self.site, self._twist, 0)
        self._tip = (*_to_path(x - _ORIGIN[0], y - _ORIGIN[1], z - _ORIGIN[2]),
                     *_to_path(*self._tip_vel.tolist()))

    def publish(self) -> None:
        self.client.set(ARM_STATE, ArmState(self._qpos.copy(), self._qvel.copy(),
                                            self._tip_pos.copy(), self._tip_rot.copy()))
        self.client.set(keys.EE_POSITION, self.position)
        wrench = self.wrench
        reading = wrench if self.faults is None else self.faults.reading(self.time, wrench)
        if reading is not None:  # None: a dropout, nothing published
            self.client.set(keys.WRENCH, reading)
        if self.diverged:
            self.client.set(ARM_FAULTS, self.diverged)

    def _undo_if_diverged(self, clock: float) -> bool:
        """MuJoCo answers a non-finite or huge position, velocity or acceleration by
        resetting the whole arm to q = 0 (a jump of most of a metre), its clock to 0, and
        counting a warning. This puts the arm back where it was before the step, at rest,
        and counts a fault for the servo's protective stop. The sign is a clock behind
        `clock`, where the step should have left it: one float a check, nothing scanned
        (in the first steps, where a reset clock looks like a normal one, the warnings)."""
        d = self.d
        if d.time > clock - 0.5 * self.period:
            if clock > 2.5 * self.period:
                return False
            w = d.warning
            if w[_BAD_QPOS].number + w[_BAD_QVEL].number + w[_BAD_QACC].number == 0:
                return False
        mujoco.mj_resetData(self.m, d)  # (which also clears the warnings)
        d.qpos[:] = self._good_q
        d.time = clock
        mujoco.mj_forward(self.m, d)
        self._pushed = True  # the reset cleared xfrc_applied: rewrite it next step
        self.diverged += 1
        return True

    def step(self) -> None:
        """One timestep from `time`: mj_step2 on the present state, then mj_step1 of the next.

        The wrench estimate describes the state at the start of the step, with the force the
        operator applied over it. Plain floats between MuJoCo calls: arrays are made only
        for what `publish` hands out."""
        m, d = self.m, self.d
        torque = self.client.get(ARM_TORQUE)
        self._ctrl[:] = 0.0 if torque is None else torque
        t = self.time
        fx, fz = self.operator.force_xz(t, *self._tip)
        if self.person is not None:
            px, pz = self.person(t)
            if px or pz:
                fx, fz = fx + px, fz + pz
        self.applied = (fx, fz)
        pushed = bool(fx or fz) or (self.external_enabled and bool(self.external.any()))
        if pushed or self._pushed:  # skipped while nobody pushes: xfrc_applied stays 0
            np.matmul(AXES, np.array(self.applied), out=self._force)
            self._force += self.external[:3]
            apply_tool_force(m, d, self._force, self.external[3:])
            self._pushed = pushed
        self._good_q[:] = self._qpos
        clock = d.time + self.period
        mujoco.mj_step2(m, d)
        diverged = self._undo_if_diverged(clock)  # MuJoCo's acceleration check, in mj_step2
        wx, wz = _to_path(*self.sensor.update_force().tolist())
        if self.noise:
            nx, nz = self._noise()
            wx, wz = wx + nx, wz + nz
        self._wrench = wx, wz
        self.steps += 1
        mujoco.mj_step1(m, d)  # positions and velocities of the new state
        if not diverged and self._undo_if_diverged(clock):  # its position and velocity checks
            self._wrench = _to_path(*self.sensor.update_force().tolist())
        self._read_tip()

    def _noise(self) -> tuple[float, float]:
        """The next two draws of `rng.normal(0, noise)`, from draws made NOISE_CHUNK at a
        time: a numpy call each step cost more than the rest of the sensor. The generator
        fills a large request one value after the other, so the values are the same."""
        k = self._noise_next
        if k == len(self._noise_drawn):
            self._noise_drawn, k = self.rng.normal(0.0, self.noise, NOISE_CHUNK).tolist(), 0
        self._noise_next = k + 2
        return self._noise_drawn[k], self._noise_drawn[k + 1]

    def tick(self, t: float) -> None:
        if self.time >= t - 0.5 * self.period:
            return  # already there (t = 0, or a jittered tick that came early)
        self.step()
        while self.time < t - 0.5 * self.period:
            self.step()
        self.publish()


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
        self.client.set(keys.EE_VELOCITY, np.array(_to_path(vx, vy, vz)))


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
        (x0, x1, x2), (z0, z1, z2), (o0, o1, o2) = _X_AXIS, _Z_AXIS, _ORIGIN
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
        return _to_path(x - _ORIGIN[0], y - _ORIGIN[1], z - _ORIGIN[2])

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


class MujocoBackend:
    """The plant of `nudge sim --backend mujoco`: the four agents on the network's board."""

    name = "mujoco"

    def __init__(self, network: Network, operator: Hand, *, seed: int = 0,
                 noise: float = 0.0, faults: Sequence[Fault] = (), **gains):
        """noise [N] wrench noise std per axis; faults: injected into the published wrench
        (sim/sensor_faults.py); gains go to `OsPPosAgent` (and `OsPPos`)."""
        board = network.board
        self.m = load_model()
        self.d = mujoco.MjData(self.m)
        start = network.carttraj.traj.reference(0.0)
        self.start_q = solve_ik(self.m, path_to_world(start[0]), rot=TOOL_ROTATION, q0=HOME_Q)
        reset_to(self.m, self.d, self.start_q)
        self.d.qvel[:] = self._joint_velocity(start[1])
        self.osppos = OsPPosAgent(self.m, board, start, **gains)
        inertia = np.zeros((self.m.nv, self.m.nv))
        mujoco.mj_forward(self.m, self.d)
        mujoco.mj_fullM(self.m, self.d, inertia)
        self.osppos.joint.tune(np.diag(inertia).copy())  # joint-space damping, for the stop
        self.physics = PhysicsAgent(self.m, self.d, board, operator, start, seed=seed,
                                    noise=noise, faults=faults)
        self.sensor_spec, self.faults = self.physics.sensor_spec, self.physics.faults
        self.velos = VelosAgent(board)
        self.osslow = OsSlowAgent(self.m, board)
        # Prime, in data-flow order: state, slow terms, filter (at the raw twist), torque.
        self.physics.publish()
        self.osslow.tick(0.0)
        self.velos.tick(0.0)
        self.osppos.tick(0.0)

    def _joint_velocity(self, v_xz: np.ndarray) -> np.ndarray:
        """Joint velocities [rad/s] giving the tip the in-plane velocity v_xz [m/s]."""
        dyn = MujocoDynamics(self.m)
        jac = dyn.tool_jacobian(self.start_q)
        twist = np.zeros(6)
        twist[:3] = AXES @ v_xz
        return np.linalg.solve(jac, twist)

    def tasks(self) -> list:
        """Scheduling order, which decides same-instant ties: physics, velos, osslow, osppos."""
        return [self.physics, self.velos, self.osslow, self.osppos]

    @property
    def position(self) -> np.ndarray:
        return self.physics.position

    @property
    def reference(self) -> np.ndarray:
        return self.physics.reference

    @property
    def applied(self) -> np.ndarray:
        return np.array(self.physics.applied)
