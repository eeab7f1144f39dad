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
