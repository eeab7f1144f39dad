"""Operational-space control holds the home pose and recovers from a push off it."""

from __future__ import annotations

import numpy as np

from nudge.sim.model import HOME_Q, orientation_error, reset_to
from nudge.sim.opspace import OscLoop


def test_home_pose_is_held_within_1_mm_for_2_s(arm):
    m, d = arm
    reset_to(m, d, HOME_Q)
    loop = OscLoop(m, d)
    loop.hold_current_pose()
    home = loop.target.pos.copy()
    worst = 0.0
    for _ in range(2000):
        loop.step()
        worst = max(worst, float(np.linalg.norm(loop.pos - home)))
    assert worst < 1e-3
    assert np.linalg.norm(orientation_error(loop.rot, loop.target.rot)) < 1e-3


def test_arm_returns_to_home_after_a_joint_velocity_kick(arm):
    """Starting with every joint moving at 0.05 rad/s the tip strays, then comes back."""
    m, d = arm
    reset_to(m, d, HOME_Q)
    loop = OscLoop(m, d)
    loop.hold_current_pose()
    d.qvel[:] = 0.05
    err = []
    for _ in range(2000):
        loop.step()
        err.append(float(np.linalg.norm(loop.pos - loop.target.pos)))
    assert max(err) > 1e-4  # the kick did move the tip
    assert max(err[-500:]) < 1e-4  # back within 0.1 mm in the last 0.5 s
    assert not loop.servo.saturated


def test_without_gravity_compensation_the_arm_sags(arm):
    """Control for the hold test: drop g(q) and the same servo no longer holds 1 mm."""
    m, d = arm
    reset_to(m, d, HOME_Q)
    loop = OscLoop(m, d)
    loop.hold_current_pose()
    worst = 0.0
    for _ in range(2000):
        loop.slow.grav[:] = 0.0
        loop.step()
        worst = max(worst, float(np.linalg.norm(loop.pos - loop.target.pos)))
    assert worst > 1e-3
