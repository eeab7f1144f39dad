"""Pinocchio and MuJoCo, loaded from the same MJCF, must describe the same arm."""

from __future__ import annotations

import mujoco
import numpy as np

from nudge.sim.dynamics import MujocoDynamics, PinocchioDynamics
from nudge.sim.model import TOOL_TIP_SITE, site_id

TOL = 1e-9


def random_configurations(m: mujoco.MjModel, n: int, seed: int = 7) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(m.jnt_range[:, 0], m.jnt_range[:, 1], size=(n, m.nv))


def test_pinocchio_matches_mujoco_on_20_random_configurations(arm):
    m, d = arm
    pin_dyn = PinocchioDynamics()
    sid = site_id(m, TOOL_TIP_SITE)
    mass = np.zeros((m.nv, m.nv))
    jac = np.zeros((6, m.nv))
    worst = dict(pos=0.0, jac=0.0, mass=0.0, grav=0.0)
    for q in random_configurations(m, 20):
        d.qpos[:] = q
        d.qvel[:] = 0.0  # then qfrc_bias is the gravity torque alone
        mujoco.mj_forward(m, d)
        mujoco.mj_fullM(m, d, mass)
        mujoco.mj_jacSite(m, d, jac[:3], jac[3:], sid)
        pos_err = np.abs(pin_dyn.tool_tip_position(q) - d.site_xpos[sid]).max()
        worst["pos"] = max(worst["pos"], pos_err)
        worst["jac"] = max(worst["jac"], np.abs(pin_dyn.tool_jacobian(q) - jac).max())
        worst["mass"] = max(worst["mass"], np.abs(pin_dyn.mass_matrix(q) - mass).max())
        worst["grav"] = max(worst["grav"], np.abs(pin_dyn.gravity_torques(q) - d.qfrc_bias).max())
    print("Pinocchio vs MuJoCo worst abs error:", worst)
    assert all(v < TOL for v in worst.values()), worst


def test_armature_and_gravity_reach_pinocchio():
    """The pitfalls of puma560.md: gravity is copied, armature is in the mass matrix."""
    pin_dyn = PinocchioDynamics()
    m = MujocoDynamics().m
    assert np.allclose(pin_dyn.model.gravity.linear, m.opt.gravity)
    assert np.allclose(pin_dyn.model.armature, m.dof_armature)
    assert np.all(m.dof_armature > 0.1)


def test_mujoco_dynamics_compute_matches_full_forward(arm):
    m, d = arm
    dyn = MujocoDynamics(m)
    jac, mass, grav = np.zeros((6, m.nv)), np.zeros((m.nv, m.nv)), np.zeros(m.nv)
    ref_mass = np.zeros((m.nv, m.nv))
    for q in random_configurations(m, 5, seed=3):
        d.qpos[:] = q
        d.qvel[:] = 0.0
        mujoco.mj_forward(m, d)
        mujoco.mj_fullM(m, d, ref_mass)
        dyn.compute(q, jac, mass, grav)
        assert np.abs(mass - ref_mass).max() < TOL
        assert np.abs(grav - d.qfrc_bias).max() < TOL
        assert np.abs(jac - dyn.tool_jacobian(q)).max() < TOL


def test_mujoco_solve_mass_is_the_inverse_of_the_mass_matrix(arm):
    m, _ = arm
    dyn = MujocoDynamics(m)
    rng = np.random.default_rng(4)
    jac, mass, grav = np.zeros((6, 6)), np.zeros((6, 6)), np.zeros(6)
    for _ in range(5):
        dyn.compute(rng.uniform(-1.0, 1.0, 6), jac, mass, grav)
        rhs = rng.normal(size=(4, 6))
        x = np.zeros_like(rhs)
        dyn.solve_mass(x, rhs)
        np.testing.assert_allclose(x @ mass, rhs, atol=1e-12)  # A symmetric: x A = rhs
