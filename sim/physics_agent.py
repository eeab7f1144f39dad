"""The `physics` agent: the PUMA 560 in MuJoCo and its wrist sensor, stepped at 1 kHz.

`physics` is the robot and its sensors: it applies the latest torque and the operator's
force (at the tool, so the wrist sensor feels it), steps MuJoCo, and publishes the joint
state, the tool-tip pose (the forward kinematics the arm's encoders give) and the wrist
sensor's estimate of the external force (tool gravity and inertia removed) plus seeded
Gaussian noise. Its tick at time t advances the world to t (one 1 ms step normally; with
scheduler jitter as many steps as it takes), so what it writes at t is the state at t.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import mujoco
import numpy as np

from nudge.runtime import keys
from nudge.runtime.blackboard import Blackboard
from nudge.runtime.sensor_health import SensorSpec

from .arm_board import (
    ARM_FAULTS,
    ARM_STATE,
    ARM_TORQUE,
    AXES,
    PLANE_ORIGIN,
    ArmState,
    ReferenceReader,
    to_path,
)
from .hand import Hand
from .model import TOOL_TIP_SITE, site_id
from .sensor_faults import WRIST_RANGE, Fault, SensorFaults
from .wrist import WristSensor, apply_tool_force

_BAD_QPOS, _BAD_QVEL, _BAD_QACC = (int(w) for w in (
    mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADQACC))
_SITE, _BODY = mujoco.mjtObj.mjOBJ_SITE, mujoco.mjtObj.mjOBJ_BODY
NOISE_CHUNK = 2048  # wrench noise values drawn at a time (two a step)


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
        self._tip = (*to_path(x - PLANE_ORIGIN[0], y - PLANE_ORIGIN[1], z - PLANE_ORIGIN[2]),
                     *to_path(*self._tip_vel.tolist()))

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
        wx, wz = to_path(*self.sensor.update_force().tolist())
        if self.noise:
            nx, nz = self._noise()
            wx, wz = wx + nx, wz + nz
        self._wrench = wx, wz
        self.steps += 1
        mujoco.mj_step1(m, d)  # positions and velocities of the new state
        if not diverged and self._undo_if_diverged(clock):  # its position and velocity checks
            self._wrench = to_path(*self.sensor.update_force().tolist())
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
