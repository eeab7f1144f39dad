"""The model's named parts, the home pose and the path plane's placement and conditioning."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from nudge.sim.model import (
    HOME_Q,
    PATH_BOX,
    PATH_NORMAL,
    PATH_ORIGIN,
    PATH_X_AXIS,
    PATH_Z_AXIS,
    TOOL_ROTATION,
    TOOL_TIP_SITE,
    body_id,
    orientation_error,
    path_to_world,
    site_id,
    solve_ik,
    torque_limits,
    world_to_path,
)

MIN_SV_POSITION = 0.25  # [m/rad] worst smallest singular value of the 3 x 6 position Jacobian
MIN_SV_HELD = 0.20  # [m/rad] same, for position moves with the orientation held (rows of J^-1)
LIMIT_MARGIN = 0.15  # [rad] distance from every joint limit


def conditioning(m: mujoco.MjModel, q: np.ndarray) -> tuple[float, float, float]:
    """(min sv of J_pos, min sv of the orientation-held position map, min sv of the 6x6 J)."""
    d = mujoco.MjData(m)
    d.qpos[:] = q
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    jac = np.zeros((6, m.nv))
    mujoco.mj_jacSite(m, d, jac[:3], jac[3:], site_id(m, TOOL_TIP_SITE))
    sv_pos = np.linalg.svd(jac[:3], compute_uv=False).min()
    # dq = J^-1 [dx; 0]: the joint motion a pure position move needs with orientation held.
    sv_held = 1.0 / np.linalg.svd(np.linalg.inv(jac)[:, :3], compute_uv=False).max()
    sv_full = np.linalg.svd(jac, compute_uv=False).min()
    return sv_pos, sv_held, sv_full


def box_points(n: int = 5) -> np.ndarray:
    w, h = PATH_BOX
    return np.array(
        [(x, z) for x in np.linspace(-w / 2, w / 2, n) for z in np.linspace(-h / 2, h / 2, n)]
    )


def test_home_pose_puts_the_tool_tip_on_the_path_origin(arm):
    m, d = arm
    d.qpos[:] = HOME_Q
    mujoco.mj_forward(m, d)
    sid = site_id(m, TOOL_TIP_SITE)
    assert np.linalg.norm(d.site_xpos[sid] - PATH_ORIGIN) < 1e-6
    assert np.linalg.norm(orientation_error(d.site_xmat[sid].reshape(3, 3), TOOL_ROTATION)) < 1e-6


def test_path_box_is_reachable_and_well_conditioned_with_orientation_held(arm):
    m, _ = arm
    worst = np.array([np.inf, np.inf, np.inf])
    margin = np.inf
    for p in box_points():
        q = solve_ik(m, path_to_world(p))
        margin = min(margin, (q - m.jnt_range[:, 0]).min(), (m.jnt_range[:, 1] - q).min())
        worst = np.minimum(worst, conditioning(m, q))
    print(f"box {PATH_BOX}: worst sv pos/held/6x6 = {worst}, limit margin {margin:.3f} rad")
    assert worst[0] > MIN_SV_POSITION
    assert worst[1] > MIN_SV_HELD
    assert margin > LIMIT_MARGIN


def test_conditioning_measure_flags_a_wrist_singularity(arm):
    """The measure above must be able to fail: q5 = 0 aligns joints 4 and 6."""
    m, _ = arm
    q = HOME_Q.copy()
    q[4] = 0.0
    sv_pos, sv_held, sv_full = conditioning(m, q + 1e-9)  # keep J invertible numerically
    assert sv_full < 1e-6
    assert sv_held < MIN_SV_HELD


def test_path_coordinates_round_trip_and_axes():
    pts = np.array([[0.2, -0.15], [-0.1, 0.05], [0.0, 0.0]])
    assert np.allclose(world_to_path(path_to_world(pts)), pts)
    assert np.allclose(path_to_world([0.0, 0.0]), PATH_ORIGIN)
    assert np.allclose(path_to_world([1.0, 0.0]) - PATH_ORIGIN, PATH_X_AXIS)
    assert np.allclose(PATH_NORMAL, [1.0, 0.0, 0.0])  # towards the operator
    assert PATH_Z_AXIS @ [0, 0, 1] == 1.0  # path z is up
    # a point off the plane projects onto it
    assert np.allclose(world_to_path(PATH_ORIGIN + 0.3 * PATH_NORMAL), [0.0, 0.0])


def test_named_parts_and_limits(arm):
    m, _ = arm
    assert m.body_mass[body_id(m, "tool")] == pytest.approx(0.3)
    assert m.opt.timestep == pytest.approx(0.001)
    assert np.allclose(m.opt.gravity, [0, 0, -9.81])
    limits = torque_limits(m)
    assert np.allclose(limits[:, 1], [97.6, 186.4, 89.4, 24.2, 20.1, 21.3])
    assert np.all(m.jnt_actfrclimited)
    assert np.all(m.geom_contype == 0) and np.all(m.geom_conaffinity == 0)
    with pytest.raises(KeyError, match="valid sites"):
        site_id(m, "no_such_site")



def test_the_box_checked_above_holds_the_rule_files_workspace():
    """`nudge check` keeps every family inside the workspace the rule files declare; the arm's
    side of that promise is the reachability and conditioning check above, on PATH_BOX."""
    from nudge.runtime.paths import shipped_catalog

    workspace = shipped_catalog().program.workspace
    w, h = PATH_BOX
    assert workspace is not None
    assert -w / 2 <= workspace.x[0] < workspace.x[1] <= w / 2
    assert -h / 2 <= workspace.z[0] < workspace.z[1] <= h / 2
