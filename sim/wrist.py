"""Wrist force/torque sensing: the external wrench on the tool, from the sensor reading.

The `force` and `torque` sensors on `ft_site` (flange face, tool-body frame) report the
wrench the parent (flange, link 6) exerts on the child (tool) in the site frame: at rest with
no contact the force reads +m g straight up. Newton-Euler on the tool alone then gives the
external wrench:

    F_ext = m (a_c - g) - f                      a_c: tool COM acceleration
    T_ext = I_c alpha + w x I_c w - t - (p_s - p_c) x f     about the tool COM

The tool's mass, COM and inertia are taken from the model (the "known tool"). a_c - g comes
straight from `mj_objectAcceleration`, which includes -g, like an accelerometer does. The
sensor and the accelerations belong to the same MuJoCo stage, so read this after `mj_step`
(or `mj_step2`) and both describe the state at the start of that step.

Apply a nudge as `d.xfrc_applied[tool_body]` (world force and torque at the tool COM): the
sensor sees it; `qfrc_applied` would move the arm the same but the sensor would not see it.
"""

from __future__ import annotations

import mujoco
import numpy as np

from nudge.sim.model import (
    FORCE_SENSOR,
    SENSOR_SITE,
    TOOL_BODY,
    TORQUE_SENSOR,
    body_id,
    site_id,
    world_to_path_vector,
)


class WristSensor:
    """External force and torque on the tool, in world and in path coordinates."""

    def __init__(
        self,
        m: mujoco.MjModel,
        *,
        tool_body: str = TOOL_BODY,
        site: str = SENSOR_SITE,
        force_sensor: str = FORCE_SENSOR,
        torque_sensor: str = TORQUE_SENSOR,
    ) -> None:
        self.m = m
        self.body = body_id(m, tool_body)
        self.site = site_id(m, site)
        self.mass = float(m.body_mass[self.body])  # [kg]
        self.inertia_principal = m.body_inertia[self.body].copy()  # [kg m^2], at the COM
        fid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, force_sensor)
        tid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, torque_sensor)
        if fid < 0 or tid < 0:
            names = [m.sensor(k).name for k in range(m.nsensor)]
            raise KeyError(f"need sensors {force_sensor!r}, {torque_sensor!r}; have {names}")
        self._fadr = int(m.sensor_adr[fid])
        self._tadr = int(m.sensor_adr[tid])
        self.force = np.zeros(3)  # external force [N], world
        self.torque = np.zeros(3)  # external torque [N m] about the tool COM, world
        self._acc = np.zeros(6)
        self._vel = np.zeros(6)
        self._f = np.zeros(3)
        self._t = np.zeros(3)
        self._iw = np.zeros(3)
        self._v3 = np.zeros(3)
        self._lever = np.zeros(3)

    def raw_world(self, d: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        """Sensor force [N] and torque [N m] (flange on tool, about the site), rotated to world."""
        rs = d.site_xmat[self.site].reshape(3, 3)
        np.matmul(rs, d.sensordata[self._fadr : self._fadr + 3], out=self._f)
        np.matmul(rs, d.sensordata[self._tadr : self._tadr + 3], out=self._t)
        return self._f, self._t

    def update(self, d: mujoco.MjData) -> np.ndarray:
        """Estimate the external wrench; returns the force [N] in world (also `self.force`)."""
        m, b = self.m, self.body
        f, t = self.raw_world(d)
        obj = mujoco.mjtObj.mjOBJ_BODY  # the body's inertial frame: COM, principal axes
        mujoco.mj_objectAcceleration(m, d, obj, b, self._acc, 0)
        # Force: tool mass times COM acceleration relative to free fall, minus the flange's push.
        np.subtract(self.mass * self._acc[3:], f, out=self.force)
        # Torque about the COM: rate of angular momentum (principal frame: I diagonal) ...
        mujoco.mj_objectAcceleration(m, d, obj, b, self._acc, 1)
        mujoco.mj_objectVelocity(m, d, obj, b, self._vel, 1)
        w, iw, v3 = self._vel[:3], self._iw, self._v3
        np.multiply(self.inertia_principal, w, out=iw)
        mujoco.mju_cross(v3, w, iw)
        v3 += self.inertia_principal * self._acc[:3]
        mujoco.mju_mulMatVec3(self.torque, d.ximat[b], v3)
        # ... minus the flange's torque about the site and the moment of its force.
        self.torque -= t
        np.subtract(d.site_xpos[self.site], d.xipos[b], out=self._lever)
        mujoco.mju_cross(v3, self._lever, f)
        self.torque -= v3
        return self.force

    def force_path(self, d: mujoco.MjData | None = None) -> np.ndarray:
        """External force in path coordinates (fx right, fz up) [N]; updates first if d given."""
        if d is not None:
            self.update(d)
        return world_to_path_vector(self.force)


def apply_tool_force(
    m: mujoco.MjModel,
    d: mujoco.MjData,
    force: np.ndarray,
    torque: np.ndarray | None = None,
    *,
    tool_body: str = TOOL_BODY,
) -> None:
    """Set the nudge: world force [N] (and torque [N m]) at the tool COM, via xfrc_applied."""
    b = body_id(m, tool_body)
    d.xfrc_applied[b, :3] = force
    d.xfrc_applied[b, 3:] = 0.0 if torque is None else torque
