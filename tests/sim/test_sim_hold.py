"""Operational-space control holds the home pose and recovers from a push off it."""

from __future__ import annotations

import numpy as np

from nudge.sim.model import HOME_Q, orientation_error, reset_to
from nudge.sim.opspace import OscLoop


def test_home_pose_is_held_within_0_1_mm_for_2_s(arm):
    m, d = arm
    reset_to(m, d, HOME_Q)
    loop = OscLoop(m, d)
    loop.hold_current_pose()
    home = loop.target.pos.copy()
    worst = 0.0
    for _ in range(2000):
        loop.step()
        worst = max(worst, float(np.linalg.norm(loop.pos - home)))
    assert worst < 1e-4
    assert np.linalg.norm(orientation_error(loop.rot, loop.target.rot)) < 1e-3


def kicked(m, d, seconds: float = 3.0, **servo: float) -> list[float]:
    """Tip error [m] at each step after every joint starts moving at 0.05 rad/s."""
    reset_to(m, d, HOME_Q)
    loop = OscLoop(m, d, **servo)
    loop.hold_current_pose()
    d.qvel[:] = 0.05
    err = []
    for _ in range(round(seconds / m.opt.timestep)):
        loop.step()
        err.append(float(np.linalg.norm(loop.pos - loop.target.pos)))
    assert not loop.servo.saturated
    return err


def test_arm_returns_to_home_after_a_joint_velocity_kick(arm):
    """The tip strays, friction stops it short of home, the integral term brings it back."""
    m, d = arm
    err = kicked(m, d)
    assert max(err) > 1e-4  # the kick did move the tip
    assert max(err[-500:]) < 1e-4  # back within 0.1 mm in the last 0.5 s


def test_without_the_integral_term_the_arm_sticks_short_of_home(arm):
    """Control for the test above: with a PD servo, Coulomb friction holds the arm where
    the servo force falls inside the stiction band."""
    m, d = arm
    err = kicked(m, d, ki=0.0, ki_rot=0.0)
    print(f"stuck at {err[-1] * 1e3:.3f} mm without the integral term")
    assert min(err[-500:]) > 1.5e-4


def test_without_gravity_compensation_the_arm_sags(arm):
    """Control for the hold test: drop g(q) and the same servo no longer holds 0.3 mm (the
    joints' stiction and the integral term then carry part of the weight)."""
    m, d = arm
    reset_to(m, d, HOME_Q)
    loop = OscLoop(m, d)
    loop.hold_current_pose()
    worst = 0.0
    for _ in range(2000):
        loop.slow.grav[:] = 0.0
        loop.step()
        worst = max(worst, float(np.linalg.norm(loop.pos - loop.target.pos)))
    assert worst > 3e-4
