"""The MJCF against Robotics Toolbox for Python: kinematics, joint map, limits, dynamics.

Two toolbox models are built from the published tables:

- the toolbox's own standard-DH Puma560 structure with the AKB86 lengths, for the forward
  kinematics and the joint-angle map of sim/assets/puma560/README.md:
  q_here = q_toolbox + (180, 180, 180, 0, 0, 0) deg, and this project's flange frame is the
  toolbox's frame 6 (the wrist centre) times Tz(0.05625 m) Rz(180 deg);
- a modified-DH (Craig) model with the AKB86 inertial parameters, the toolbox's
  `mdl_puma560akb`, for g(q), M(q) and C(q, qd) qd. The MJCF's tool is welded to the flange;
  here it is lumped into link 6.

Armature convention: the MJCF's joint armature is the motor rotor inertia reflected through
the gearbox, Jm G^2 (kg m^2, link side), which the toolbox adds to M(q) when Jm and G are set.
M(q) is compared without it (toolbox Jm = 0, MJCF armature subtracted), then the armature on
its own. Jm is AKB86's (291, 409, 299, 35, 35, 35 x 1e-6 kg m^2), not the stock toolbox
Puma560's (200 and 33 x 1e-6).

roboticstoolbox-python has no `puma560akb` model, so the AKB86 table is written out below.
The dynamics tests therefore check the toolbox's recursive Newton-Euler against MuJoCo's on
the same published numbers: that the MJCF places every frame, COM and inertia the way the
modified-DH convention means them. The stock Puma560 (other parameter sources: CA94's
consensus, d4 = 0.4318 m, a 0.67183 m pedestal) differs from both by up to 2.4 N m of
gravity torque on joint 2, as the parameter literature does.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from nudge.sim.dynamics import MujocoDynamics
from nudge.sim.model import JOINT_NAMES, TOOL_BODY, body_id, load_model

TOLERANCE = 1e-9
CONFIGURATIONS = 50
OFFSET = np.radians([180.0, 180.0, 180.0, 0.0, 0.0, 0.0])  # q_here - q_toolbox
FLANGE = 0.05625  # [m] wrist centre to flange along z6 (AKB86 d6)
SHOULDER = 0.672  # [m] shoulder axis above the floor (the MJCF's pedestal)

# AKB86 as the toolbox's mdl_puma560akb gives it (modified DH): d, a, alpha [m, rad]; mass
# [kg]; COM in the link frame [m]; principal inertia about the COM [kg m^2]; rotor inertia
# Jm [kg m^2] and gear ratio G. Link 1's mass was not measured (0 here, 1 kg in the MJCF:
# its COM is on the joint-1 axis, so neither value may change a torque).
AKB86 = (
    dict(d=0.0, a=0.0, alpha=0.0, m=0.0, r=(0, 0, 0), I=(0, 0, 0.35), Jm=291e-6,
         G=-62.6111),
    dict(d=0.2435, a=0.0, alpha=-math.pi / 2, m=17.4, r=(0.068, 0.006, -0.016),
         I=(0.13, 0.524, 0.539), Jm=409e-6, G=107.815),
    dict(d=-0.0934, a=0.4318, alpha=0.0, m=4.8, r=(0, -0.070, 0.014), I=(0.066, 0.0125, 0.066),
         Jm=299e-6, G=-53.7063),
    dict(d=0.4331, a=-0.0203, alpha=math.pi / 2, m=0.82, r=(0, 0, -0.019),
         I=(1.8e-3, 1.8e-3, 1.3e-3), Jm=35e-6, G=76.0364),
    dict(d=0.0, a=0.0, alpha=-math.pi / 2, m=0.34, r=(0, 0, 0), I=(0.3e-3, 0.3e-3, 0.4e-3),
         Jm=35e-6, G=71.923),
    dict(d=0.0, a=0.0, alpha=math.pi / 2, m=0.09, r=(0, 0, 0.032),
         I=(0.15e-3, 0.15e-3, 0.04e-3), Jm=35e-6, G=76.686),
)


@pytest.fixture(scope="module")
def arm() -> mujoco.MjModel:
    return load_model()


def configurations(m: mujoco.MjModel, seed: int) -> np.ndarray:
    """Random joint angles [rad] inside the MJCF's limits, (CONFIGURATIONS, 6)."""
    rng = np.random.default_rng(seed)
    return rng.uniform(m.jnt_range[:, 0], m.jnt_range[:, 1], size=(CONFIGURATIONS, m.nv))


def tool_in_link6(m: mujoco.MjModel) -> tuple[float, np.ndarray, np.ndarray]:
    """The tool body as mass [kg], COM [m] and inertia about its COM [kg m^2], link-6 frame."""
    tool = body_id(m, TOOL_BODY)
    rot = np.empty(9)
    mujoco.mju_quat2Mat(rot, m.body_iquat[tool])
    rot = rot.reshape(3, 3)
    com = m.body_pos[tool] + m.body_ipos[tool]  # the tool body is not rotated in link 6
    assert np.allclose(m.body_quat[tool], [1, 0, 0, 0])
    return float(m.body_mass[tool]), com, rot @ np.diag(m.body_inertia[tool]) @ rot.T


def lumped(mass: float, com: np.ndarray, inertia: np.ndarray, other: tuple) -> tuple:
    """Two rigid bodies in one frame as one: mass, COM and inertia about the new COM."""
    m2, c2, i2 = other
    total = mass + m2
    c = (mass * com + m2 * c2) / total

    def shifted(mk: float, ck: np.ndarray, ik: np.ndarray) -> np.ndarray:
        r = ck - c
        return ik + mk * (r @ r * np.eye(3) - np.outer(r, r))

    return total, c, shifted(mass, com, inertia) + shifted(m2, c2, i2)


def akb_robot(rtb, m: mujoco.MjModel, *, motors: bool):
    """The toolbox's modified-DH AKB86 model, the MJCF's tool lumped into link 6."""
    from spatialmath import SE3

    links = []
    for k, p in enumerate(AKB86):
        mass, com, inertia = p["m"], np.array(p["r"], float), np.diag(p["I"])
        if k == 5:
            mass, com, inertia = lumped(mass, com, inertia, tool_in_link6(m))
        links.append(rtb.RevoluteMDH(
            d=p["d"], a=p["a"], alpha=p["alpha"], m=mass, r=com, I=inertia,
            Jm=p["Jm"] if motors else 0.0, G=p["G"], B=0.0, Tc=[0.0, 0.0]))
    return rtb.DHRobot(links, name="puma560akb", base=SE3.Tz(SHOULDER))


def standard_robot(rtb):
    """The toolbox's Puma560 (standard DH) structure with the AKB86 lengths."""
    stock = rtb.models.DH.Puma560()
    d = (SHOULDER, 0.0, 0.2435 - 0.0934, 0.4331, 0.0, 0.0)  # AKB86's d2 + d3 is the offset
    a = (0.0, 0.4318, 0.0203, 0.0, 0.0, 0.0)
    links = [rtb.RevoluteDH(d=d[k], a=a[k], alpha=stock.links[k].alpha) for k in range(6)]
    return rtb.DHRobot(links, name="puma560 (AKB86 lengths)")


def flange_error(rtb, m: mujoco.MjModel, offset: np.ndarray, to_flange) -> float:
    """Worst difference between the MJCF's flange pose and the toolbox's frame 6 times
    `to_flange`, with q_here = q_toolbox + offset, over random configurations [m, or 1]."""
    d = mujoco.MjData(m)
    robot = standard_robot(rtb)
    flange = body_id(m, TOOL_BODY)  # the tool body's frame is the flange face
    worst = 0.0
    for q in configurations(m, 1):
        d.qpos[:] = q
        mujoco.mj_kinematics(m, d)
        pose = robot.fkine(q - offset) * to_flange
        worst = max(worst, np.abs(pose.t - d.xpos[flange]).max(),
                    np.abs(pose.R - d.xmat[flange].reshape(3, 3)).max())
    return worst


def test_forward_kinematics_match_the_toolbox_under_the_joint_map(rtb, arm):
    from spatialmath import SE3

    worst = flange_error(rtb, arm, OFFSET, SE3.Tz(FLANGE) * SE3.Rz(math.pi))
    print(f"flange pose against the toolbox: {worst:.1e}")
    assert worst < TOLERANCE


@pytest.mark.parametrize("wrong", ["offset 1e-6 rad on j2", "no Rz(180)", "old sign map"])
def test_a_slightly_wrong_map_fails_the_comparison(rtb, arm, wrong):
    """Controls for the test above: each of these maps is measurably wrong."""
    from spatialmath import SE3

    offset, to_flange = OFFSET.copy(), SE3.Tz(FLANGE) * SE3.Rz(math.pi)
    if wrong == "offset 1e-6 rad on j2":
        offset[1] += 1e-6
    elif wrong == "no Rz(180)":
        to_flange = SE3.Tz(FLANGE)
    if wrong != "old sign map":
        assert flange_error(rtb, arm, offset, to_flange) > 100 * TOLERANCE
        return
    # The map the model's README once gave, q_here = s q_toolbox: orientations right, the
    # shoulder offset on the other side, so the flange lands about 0.3 m away.
    d = mujoco.MjData(arm)
    robot = standard_robot(rtb)
    flange = body_id(arm, TOOL_BODY)
    signs = np.array([1, -1, -1, 1, -1, 1])
    worst = 0.0
    for q in configurations(arm, 2):
        d.qpos[:] = signs * q
        mujoco.mj_kinematics(arm, d)
        worst = max(worst, np.linalg.norm((robot.fkine(q) * SE3.Tz(FLANGE)).t - d.xpos[flange]))
    print(f"old sign map: flange up to {worst:.3f} m off")
    assert worst > 0.25


def test_joint_limits_are_the_toolboxs_mapped(rtb, arm):
    """The MJCF's ranges are the toolbox's Puma560 qlim ([WC91]) under the joint map."""
    stock = rtb.models.DH.Puma560()
    expected = np.degrees(stock.qlim.T + OFFSET[:, None])
    assert np.allclose(np.degrees(arm.jnt_range), expected, atol=1e-9), dict(
        zip(JOINT_NAMES, np.degrees(arm.jnt_range).tolist(), strict=True))


def test_friction_is_the_toolboxs_reflected_to_the_link_side(rtb, arm):
    """frictionloss = mean Coulomb |Tc| G (symmetric: MuJoCo has one value per joint) and
    damping = B G^2, from the toolbox's Puma560 tables, to the MJCF's rounding."""
    stock = rtb.models.DH.Puma560()
    for k, link in enumerate(stock.links):
        coulomb = 0.5 * (abs(link.Tc[0]) + abs(link.Tc[1])) * abs(link.G)
        assert arm.dof_frictionloss[k] == pytest.approx(coulomb, rel=5e-4), JOINT_NAMES[k]
        assert arm.dof_damping[k] == pytest.approx(link.B * link.G**2, rel=5e-4), JOINT_NAMES[k]


def test_gravity_mass_matrix_and_coriolis_match_the_toolbox(rtb, arm):
    m = arm
    robot = akb_robot(rtb, m, motors=False)
    dyn = MujocoDynamics(m)
    data = mujoco.MjData(m)
    armature = np.diag(m.dof_armature)
    rng = np.random.default_rng(3)
    worst = {"g": 0.0, "M": 0.0, "C qd": 0.0}
    for q in configurations(m, 4):
        qd = rng.uniform(-2.0, 2.0, m.nv)  # [rad/s]
        g = dyn.gravity_torques(q)
        mass = dyn.mass_matrix(q) - armature
        data.qpos[:], data.qvel[:] = q, qd
        mujoco.mj_forward(m, data)
        coriolis = data.qfrc_bias - g  # C(q, qd) qd + g(q), gravity taken off
        worst["g"] = max(worst["g"], np.abs(robot.gravload(q) - g).max())
        worst["M"] = max(worst["M"], np.abs(robot.inertia(q) - mass).max())
        worst["C qd"] = max(worst["C qd"], np.abs(robot.coriolis(q, qd) @ qd - coriolis).max())
    print("against the toolbox: " + ", ".join(f"{k} {v:.1e}" for k, v in worst.items()))
    assert max(worst.values()) < TOLERANCE


def test_armature_is_the_rotor_inertia_times_the_gear_ratio_squared(rtb, arm):
    """The toolbox with Jm and G set adds diag(Jm G^2) to M(q); the MJCF's armature is that
    diagonal, rounded to four decimals."""
    m = arm
    with_motors, without = akb_robot(rtb, m, motors=True), akb_robot(rtb, m, motors=False)
    q = configurations(m, 5)[0]
    added = with_motors.inertia(q) - without.inertia(q)
    expected = np.array([p["Jm"] * p["G"] ** 2 for p in AKB86])
    assert np.allclose(added, np.diag(expected), rtol=0, atol=1e-12)
    assert np.allclose(m.dof_armature, expected, rtol=0, atol=5e-5)
