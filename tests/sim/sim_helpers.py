"""Test-only helpers for the simulated robot: a rectangle reference and a tracking run.

Kept out of `nudge.sim` on purpose: the trajectory generator belongs to another layer.
"""

from __future__ import annotations

import mujoco
import numpy as np

from nudge.sim.model import (
    PATH_X_AXIS,
    PATH_Z_AXIS,
    orientation_error,
    path_to_world,
    reset_to,
    solve_ik,
)
from nudge.sim.opspace import OscLoop

WIDTH, HEIGHT, PERIOD = 0.30, 0.20, 8.0  # rectangle [m], [m], lap time [s]


def rectangle_reference(
    t: float, *, width: float, height: float, period: float
) -> tuple[np.ndarray, np.ndarray]:
    """Constant-speed lap of a centred rectangle, counter-clockwise from the bottom-left
    corner: path position (x, z) [m] and velocity [m/s] at time t [s]. Piecewise linear."""
    corners = np.array(
        [
            [-width / 2, -height / 2],
            [width / 2, -height / 2],
            [width / 2, height / 2],
            [-width / 2, height / 2],
        ]
    )
    speed = 2.0 * (width + height) / period
    s = (t % period) * speed
    for i in range(4):
        a, b = corners[i], corners[(i + 1) % 4]
        side = float(np.linalg.norm(b - a))
        if s <= side or i == 3:
            u = (b - a) / side
            return a + u * s, u * speed
        s -= side
    raise AssertionError("unreachable")


def set_path_target(loop: OscLoop, p_xz: np.ndarray, v_xz: np.ndarray) -> None:
    """Point the controller at a path position and velocity, orientation unchanged."""
    loop.target.pos[:] = path_to_world(p_xz)
    loop.target.vel[:3] = v_xz[0] * PATH_X_AXIS + v_xz[1] * PATH_Z_AXIS
    loop.target.vel[3:] = 0.0


def start_on_rectangle(m: mujoco.MjModel, d: mujoco.MjData, **gains: float) -> OscLoop:
    """Arm at rest on the rectangle's first corner, controller holding it."""
    start, _ = rectangle_reference(0.0, width=WIDTH, height=HEIGHT, period=PERIOD)
    reset_to(m, d, solve_ik(m, path_to_world(start)))
    loop = OscLoop(m, d, **gains)
    loop.hold_current_pose()
    return loop


def track_step(loop: OscLoop) -> np.ndarray:
    """Aim at the rectangle at the present time, step once; returns the tip error [m].

    loop.pos is the tip at d.time before the step, the same instant as the target."""
    p, v = rectangle_reference(loop.d.time, width=WIDTH, height=HEIGHT, period=PERIOD)
    set_path_target(loop, p, v)
    loop.step()
    return loop.pos - loop.target.pos


def orientation_drift(loop: OscLoop) -> float:
    """Angle [rad] between the tool's orientation and the held one."""
    return float(np.linalg.norm(orientation_error(loop.rot, loop.target.rot)))


def rms(err: np.ndarray) -> float:
    """RMS of the norms of an (n, 3) error array."""
    return float(np.sqrt(np.mean(np.sum(err**2, axis=1))))
