"""Rigid-body quantities of the arm at a joint configuration q, from two engines.

The operational-space controller needs the tool-tip Jacobian J(q), the joint-space mass
matrix A(q) (armature included) and the gravity torques g(q). Both classes here compute them
on their own private data from the same MJCF, so the slow controller part never touches the
simulator's `MjData` (it will read q from a blackboard):

- `PinocchioDynamics`: `pinocchio.buildModelFromMJCF` on the same file, gravity copied from
  MuJoCo (Pinocchio ignores `<option gravity>`), the tool tip as an operational frame.
- `MujocoDynamics`: the same from MuJoCo's own functions (mj_jacSite, mj_fullM, mj_rne).

They agree to ~1e-14 (tests/sim/test_sim_dynamics.py). The controller uses `MujocoDynamics`
by default: J, A and g together take about 3 us against 11 us for Pinocchio's Python bindings
(benches/bench_sim.py). Both are fast enough for a 100 Hz osslow; MuJoCo's is cheaper and
needs no second model in the loop. Pinocchio is kept as the independent check.
"""

from __future__ import annotations

import xml.etree.ElementTree as ElementTree
from pathlib import Path
from typing import Protocol

import mujoco
import numpy as np

from nudge.sim.model import MODEL_PATH, TOOL_TIP_SITE, load_model, site_id


class Dynamics(Protocol):
    """What the slow controller part needs: J, A and g at q, written into given arrays.

    A back end may also offer `solve_mass(x, y)`, x = A^-1 y with the A of its last
    `compute` (MuJoCo's does, from its own factor of A); `OsSlow` uses it where present and
    numpy's solve on `mass` where not."""

    nv: int

    def compute(self, q: np.ndarray, jac: np.ndarray, mass: np.ndarray, grav: np.ndarray) -> None:
        """Fill jac (6, nv) [m/rad; rad/rad], mass (nv, nv) [kg m^2], grav (nv,) [N m]."""
        ...


def mjcf_gravity(path: Path | str) -> np.ndarray:
    """[m/s^2] the `<option gravity>` of an MJCF file, MuJoCo's default if it gives none."""
    option = ElementTree.parse(path).getroot().find("option")
    text = option.get("gravity") if option is not None else None
    return np.array([float(v) for v in (text or "0 0 -9.81").split()])


class PinocchioDynamics:
    """Pinocchio model of the MJCF, with the tool-tip site as frame `site`.

    Pinocchio is imported here, on first use, not with the module: it takes about 80 ms,
    which `nudge sim` on MuJoCo (whose osslow uses `MujocoDynamics`) never needs."""

    def __init__(self, path: Path | str = MODEL_PATH, *, site: str = TOOL_TIP_SITE) -> None:
        import pinocchio

        self.pin = pin = pinocchio
        self.model = pin.buildModelFromMJCF(str(path))
        # Pinocchio does not read <option gravity>: take it from the file (MuJoCo's default
        # when absent), without MuJoCo, so that a real arm's loop runs on Pinocchio alone.
        self.model.gravity.linear = mjcf_gravity(path)
        self.data = self.model.createData()
        if not self.model.existFrame(site):
            names = [f.name for f in self.model.frames]
            raise KeyError(f"no frame {site!r}; valid frames: {names}")
        self.frame_id = self.model.getFrameId(site)
        self.nv = self.model.nv

    def tool_tip_position(self, q: np.ndarray) -> np.ndarray:
        """Tool-tip position [m] in world."""
        self.pin.framesForwardKinematics(self.model, self.data, q)
        return self.data.oMf[self.frame_id].translation.copy()

    def tool_jacobian(self, q: np.ndarray) -> np.ndarray:
        """6 x nv tool-tip Jacobian, LOCAL_WORLD_ALIGNED: rows (v [m/s], w [rad/s]) in world."""
        return self.pin.computeFrameJacobian(
            self.model, self.data, q, self.frame_id, self.pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Joint-space mass matrix A(q) [kg m^2], motor armature included, symmetric."""
        a = self.pin.crba(self.model, self.data, q)
        return np.triu(a) + np.triu(a, 1).T  # crba fills the upper triangle only

    def gravity_torques(self, q: np.ndarray) -> np.ndarray:
        """Joint torques [N m] that balance gravity at q."""
        return self.pin.computeGeneralizedGravity(self.model, self.data, q).copy()

    def compute(self, q: np.ndarray, jac: np.ndarray, mass: np.ndarray, grav: np.ndarray) -> None:
        jac[:] = self.tool_jacobian(q)
        mass[:] = self.mass_matrix(q)
        grav[:] = self.pin.computeGeneralizedGravity(self.model, self.data, q)


class MujocoDynamics:
    """The same quantities from MuJoCo, on a private MjData."""

    def __init__(self, m: mujoco.MjModel | None = None, *, site: str = TOOL_TIP_SITE) -> None:
        self.m = load_model() if m is None else m
        self.d = mujoco.MjData(self.m)
        self.site = site_id(self.m, site)
        self.nv = self.m.nv
        self._zero = np.zeros(self.nv)

    def _position_stage(self, q: np.ndarray) -> None:
        d = self.d
        d.qpos[:] = q
        d.qvel[:] = self._zero
        mujoco.mj_kinematics(self.m, d)
        mujoco.mj_comPos(self.m, d)

    def tool_tip_position(self, q: np.ndarray) -> np.ndarray:
        """Tool-tip position [m] in world."""
        self._position_stage(q)
        return self.d.site_xpos[self.site].copy()

    def tool_jacobian(self, q: np.ndarray) -> np.ndarray:
        """6 x nv tool-tip Jacobian, rows (v [m/s], w [rad/s]) in world."""
        jac = np.empty((6, self.nv))
        self._position_stage(q)
        mujoco.mj_jacSite(self.m, self.d, jac[:3], jac[3:], self.site)
        return jac

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Joint-space mass matrix [kg m^2], armature included."""
        mass = np.empty((self.nv, self.nv))
        self._position_stage(q)
        mujoco.mj_crb(self.m, self.d)
        mujoco.mj_fullM(self.m, self.d, mass)
        return mass

    def gravity_torques(self, q: np.ndarray) -> np.ndarray:
        """Joint torques [N m] that balance gravity at q (RNE with qvel = qacc = 0)."""
        grav = np.empty(self.nv)
        self._position_stage(q)
        mujoco.mj_rne(self.m, self.d, 0, grav)
        return grav

    def compute(self, q: np.ndarray, jac: np.ndarray, mass: np.ndarray, grav: np.ndarray) -> None:
        m, d = self.m, self.d
        self._position_stage(q)
        mujoco.mj_jacSite(m, d, jac[:3], jac[3:], self.site)
        mujoco.mj_crb(m, d)
        mujoco.mj_fullM(m, d, mass)
        mujoco.mj_rne(m, d, 0, grav)

    def solve_mass(self, x: np.ndarray, y: np.ndarray) -> None:
        """x = A^-1 y, row by row (x, y: (k, nv), C order), with A from the last `compute`:
        MuJoCo's own sparse factor of A, a fifth of numpy.linalg.solve's cost on 6x6."""
        mujoco.mj_factorM(self.m, self.d)
        mujoco.mj_solveM(self.m, self.d, x, y)
