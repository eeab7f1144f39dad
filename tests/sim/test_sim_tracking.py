"""Tracking a 0.30 m x 0.20 m rectangle, 8 s per lap, with the tool orientation held."""

from __future__ import annotations

import numpy as np
from sim_helpers import PERIOD, orientation_drift, rms, start_on_rectangle, track_step


def track(m, d, *, laps: int = 2, **gains: float) -> list[np.ndarray]:
    """Run `laps` laps from the first corner; per lap, the tool-tip errors [m] (n, 3)."""
    loop = start_on_rectangle(m, d, **gains)
    steps = round(PERIOD / m.opt.timestep)
    out = []
    for _ in range(laps):
        out.append(np.array([track_step(loop) for _ in range(steps)]))
        assert orientation_drift(loop) < 1e-2
    return out


def test_rectangle_rms_error_under_2_mm_after_one_lap(arm):
    m, d = arm
    lap1, lap2 = track(m, d)
    print(
        f"rectangle RMS lap 1 {rms(lap1) * 1e3:.3f} mm, lap 2 {rms(lap2) * 1e3:.3f} mm, "
        f"max lap 2 {np.linalg.norm(lap2, axis=1).max() * 1e3:.3f} mm"
    )
    assert rms(lap2) < 2e-3


def test_soft_gains_track_worse(arm):
    """The figure above depends on the gains: a much softer servo must do clearly worse."""
    m, d = arm
    stiff = rms(track(m, d, laps=1)[0])
    soft = rms(track(m, d, laps=1, kp=100.0, kv=20.0)[0])
    assert soft > 3 * stiff


def sine_rms(m, d, *, feedforward: bool) -> float:
    """RMS error [m] over 4 s of a 0.15 m, 0.25 Hz side-to-side sine, after 4 s settling.

    Joint friction is zeroed and the integral term is off, so that only the inertial lag
    that feed-forward removes is left: the friction compensation would hide it otherwise."""
    from nudge.sim.model import PATH_X_AXIS, path_to_world, reset_to, solve_ik
    from nudge.sim.opspace import OscLoop

    amp, omega = 0.15, 2.0 * np.pi / 4.0  # [m], [rad/s]
    m.dof_damping[:] = 0.0
    m.dof_frictionloss[:] = 0.0
    reset_to(m, d, solve_ik(m, path_to_world([0.0, 0.0])))
    d.qvel[:] = 0.0
    loop = OscLoop(m, d, ki=0.0, ki_rot=0.0)
    loop.servo.feedforward = feedforward
    loop.hold_current_pose()
    err = []
    for k in range(8000):
        t = d.time
        loop.target.pos[:] = path_to_world([amp * np.sin(omega * t), 0.0])
        loop.target.vel[:3] = amp * omega * np.cos(omega * t) * PATH_X_AXIS
        loop.target.acc[:3] = -amp * omega**2 * np.sin(omega * t) * PATH_X_AXIS
        loop.step()
        if k >= 4000:
            err.append(loop.pos - loop.target.pos)
    return rms(np.array(err))


def test_acceleration_feedforward_cuts_the_error_on_a_smooth_path(arm):
    m, d = arm
    with_ff, without = sine_rms(m, d, feedforward=True), sine_rms(m, d, feedforward=False)
    print(f"sine RMS with feed-forward {with_ff * 1e3:.4f} mm, without {without * 1e3:.4f} mm")
    assert with_ff < 0.5 * without
