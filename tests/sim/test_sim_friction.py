"""The joints' Coulomb friction: a joint sticks like a real PUMA's, and the controller tracks.

Physics through real MuJoCo; the whole network through `run_script` on the MuJoCo backend.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from nudge.sessions import session
from nudge.sessions.script import parse_script
from nudge.sim.dynamics import MujocoDynamics
from nudge.sim.model import HOME_Q, load_model, reset_to, torque_limits
from nudge.sim.mujoco_backend import MujocoBackend
from nudge.sim.opspace import JointFriction, OscTarget, OsPPos, OsSlow

RECTANGLE = "start: {shape: rectangle}\nduration: 3\n"
TOP_PUSH = """start: {shape: rectangle}
duration: 7
impulses:
  - {near: [0.0, 0.10], force: [0, 15], duration: 0.3}
"""


def joint_travel(fraction: float, joint: int) -> float:
    """[deg] how far `joint` turns in 1 s from rest at home, gravity held exactly, under
    `fraction` of its Coulomb friction as extra torque."""
    m = load_model()
    d = mujoco.MjData(m)
    dyn = MujocoDynamics(load_model())
    reset_to(m, d, HOME_Q)
    for _ in range(1000):
        d.ctrl[:] = dyn.gravity_torques(d.qpos)
        d.ctrl[joint] += fraction * m.dof_frictionloss[joint]
        mujoco.mj_step(m, d)
    return abs(math.degrees(d.qpos[joint] - HOME_Q[joint]))


@pytest.mark.parametrize("joint", range(6))
def test_a_joint_sticks_below_its_breakaway_torque_and_turns_above_it(joint):
    assert joint_travel(0.8, joint) < 0.01
    assert joint_travel(1.2, joint) > 1.0


def tracking_rms(monkeypatch, **servo) -> float:
    """[m] RMS tip-to-reference distance after the first second of a 3 s rectangle."""
    def factory(network, operator, script, seed):
        return MujocoBackend(network, operator, seed=seed, noise=script.noise, **servo)

    monkeypatch.setitem(session.BACKENDS, "mujoco-test", factory)
    result = session.run_script(parse_script(RECTANGLE), backend="mujoco-test")
    rows = np.array([row[:5] for row in result.trace.rows], dtype=float)
    err = np.linalg.norm(rows[:, 1:3] - rows[:, 3:5], axis=1)
    return math.sqrt(float(np.mean(err[rows[:, 0] >= 1.0] ** 2)))


def test_the_paper_law_lags_on_the_real_arm_and_the_compensation_tracks(monkeypatch):
    paper = tracking_rms(monkeypatch, friction=None, ki=0.0, ki_rot=0.0)
    shipped = tracking_rms(monkeypatch)
    print(f"\nrectangle with friction: paper's law {paper * 1e3:.3f} mm RMS, "
          f"shipped {shipped * 1e3:.3f} mm")
    assert paper > 2e-3
    assert shipped < 0.5e-3


def test_a_friction_model_a_third_off_still_tracks(monkeypatch):
    """The integral term absorbs a friction model that is off; the feed-forward alone lags."""
    m = load_model()
    for scale in (0.7, 1.3):
        wrong = JointFriction.of_model(m, scale=scale)
        shipped = tracking_rms(monkeypatch, friction=wrong)
        alone = tracking_rms(monkeypatch, friction=wrong, ki=0.0, ki_rot=0.0)
        print(f"\nfriction model x{scale}: {shipped * 1e3:.3f} mm RMS, "
              f"{alone * 1e3:.3f} mm without the integral term")
        assert shipped < 0.3e-3, scale
        assert alone > 0.5e-3, scale


def test_the_integral_term_holds_still_while_the_operator_pushes():
    m = load_model()
    slow = OsSlow(MujocoDynamics(m))
    slow.update(HOME_Q)
    servo = OsPPos(torque_limits(m))
    target = OscTarget()
    pos = target.pos + np.array([1e-3, 0.0, 0.0])
    servo.hold_integral = True
    for _ in range(100):
        servo.update(pos, target.rot, np.zeros(6), target, slow)
    assert not servo.integral.any()
    servo.hold_integral = False
    servo.update(pos, target.rot, np.zeros(6), target, slow)
    assert servo.integral[0] > 0.0


def test_the_pushed_arm_does_not_spring_back_past_the_path(monkeypatch):
    """A 15 N push up on the top side: the tool yields upwards, and when the push ends it
    comes back without overshooting downwards by more than it yielded."""
    def factory(network, operator, script, seed):
        return MujocoBackend(network, operator, seed=seed, noise=script.noise)

    monkeypatch.setitem(session.BACKENDS, "mujoco-test", factory)
    result = session.run_script(parse_script(TOP_PUSH), backend="mujoco-test")
    start = result.backend.physics.operator.fired[0][1]
    rows = np.array([row[:5] for row in result.trace.rows], dtype=float)
    t, up = rows[:, 0], rows[:, 2] - rows[:, 4]  # [m] tip above the reference
    pushed = up[(t >= start) & (t <= start + 0.3)].max()
    after = up[(t > start + 0.3) & (t < start + 2.0)].min()
    print(f"\ntop push: yields {pushed * 1e3:.3f} mm up, then {-after * 1e3:.3f} mm down")
    assert pushed > 0.2e-3
    assert -after < 0.5 * pushed


def test_the_integral_term_stops_at_its_windup():
    m = load_model()
    slow = OsSlow(MujocoDynamics(m))
    slow.update(HOME_Q)
    servo = OsPPos(torque_limits(m), windup=2.0, windup_rot=3.0)
    target = OscTarget()
    pos = target.pos + np.array([1e-3, -1e-3, 0.0])  # 1 mm off, held for 10 s of calls
    for _ in range(10000):
        servo.update(pos, target.rot, np.zeros(6), target, slow)
    np.testing.assert_allclose(servo.integral[:3], [2.0, -2.0, 0.0])  # ki times the integral
    np.testing.assert_allclose(servo.integral[3:], 0.0, atol=1e-12)


def test_jinv_inverts_the_jacobian_and_the_feedforward_follows_it():
    m = load_model()
    slow = OsSlow(MujocoDynamics(m))
    slow.update(HOME_Q)
    np.testing.assert_allclose(slow.jinv @ slow.jac, np.eye(6), atol=5e-3)  # damped: ~1e-3
    twist = np.array([0.0, 0.1, 0.05, 0.0, 0.0, 0.0])  # [m/s] a move in the path plane
    friction = JointFriction.of_model(m)
    with_ff = OsPPos(torque_limits(m), friction=friction, ki=0.0, ki_rot=0.0)
    without = OsPPos(torque_limits(m), ki=0.0, ki_rot=0.0)
    target = OscTarget()
    target.vel[:] = twist
    args = (target.pos, target.rot, twist, target, slow)
    added = with_ff.update(*args) - without.update(*args)
    qdot = np.linalg.solve(slow.jac, twist)
    np.testing.assert_allclose(added, friction.torque(qdot), rtol=0, atol=0.05)  # [N m]
    assert np.all(np.sign(added[np.abs(qdot) > 0.02]) == np.sign(qdot[np.abs(qdot) > 0.02]))
