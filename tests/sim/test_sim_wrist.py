"""The wrist F/T estimate recovers a nudge applied through xfrc_applied while tracking."""

from __future__ import annotations

import math

import numpy as np
from sim_helpers import PERIOD, start_on_rectangle, track_step

from nudge.sim.model import PATH_X_AXIS, PATH_Z_AXIS, world_to_path_vector
from nudge.sim.wrist import WristSensor, apply_tool_force

PEAK = 15.0  # [N] half-sine peak
DURATION = 0.3  # [s]
ANGLE = math.radians(30.0)  # direction in the path plane, from path x towards path z
T_ON = PERIOD + 1.0  # [s] second lap, middle of the bottom side


def nudge_force(t: float) -> np.ndarray:
    """World force [N] of the half-sine nudge at time t [s]."""
    if not T_ON <= t < T_ON + DURATION:
        return np.zeros(3)
    mag = PEAK * math.sin(math.pi * (t - T_ON) / DURATION)
    return mag * (math.cos(ANGLE) * PATH_X_AXIS + math.sin(ANGLE) * PATH_Z_AXIS)


def run(m, d, *, push: bool, t_end: float = T_ON + 1.5):
    """Track the rectangle, optionally nudged; per step: time, applied, estimated, tip error."""
    loop = start_on_rectangle(m, d)
    wrist = WristSensor(m)
    rows = []
    while d.time < t_end - 1e-9:
        t = d.time
        f = nudge_force(t) if push else np.zeros(3)
        apply_tool_force(m, d, f)
        err = track_step(loop)
        rows.append((t, f, wrist.update(d).copy(), err, loop.pos.copy()))
    t, f, est, err, pos = (np.array(c) for c in zip(*rows, strict=True))
    return t, f, est, err, pos


def test_half_sine_nudge_is_recovered_in_magnitude_and_direction(arm):
    m, d = arm
    t, applied, est, _, pos = run(m, d, push=True)
    on = (t >= T_ON) & (t < T_ON + DURATION)
    mean_applied = world_to_path_vector(applied[on].mean(axis=0))
    mean_est = world_to_path_vector(est[on].mean(axis=0))
    rel = abs(np.linalg.norm(mean_est) - np.linalg.norm(mean_applied)) / np.linalg.norm(
        mean_applied
    )
    cos = mean_est @ mean_applied / (np.linalg.norm(mean_est) * np.linalg.norm(mean_applied))
    angle = math.degrees(math.acos(min(1.0, cos)))
    print(
        f"nudge mean applied {mean_applied} N, estimated {mean_est} N, "
        f"magnitude error {rel * 100:.3f} %, direction error {angle:.4f} deg"
    )
    assert np.linalg.norm(mean_applied) > 0.6 * PEAK  # 2/pi of the peak, the window is right
    assert rel < 0.10
    assert angle < 5.0


def test_nudge_deflects_the_tip_then_it_settles(arm):
    """Compare with an unpushed run on the same reference: the nudge moves the tip
    (compliance of the servo), then the tip returns to the unpushed path."""
    m, d = arm
    t, _, _, _, pushed = run(m, d, push=True)
    _, _, _, _, base = run(m, d, push=False)
    defl = np.linalg.norm(pushed - base, axis=1)
    peak = defl.max()
    after = t >= T_ON + DURATION
    settled = t[after][np.nonzero(defl[after] > 0.05 * peak)[0][-1] + 1]
    print(
        f"nudge peak deflection {peak * 1e3:.3f} mm at t - t_on = "
        f"{t[defl.argmax()] - T_ON:.3f} s; within 5 % of peak {settled - T_ON:.3f} s "
        "after onset"
    )
    assert 1e-4 < peak < 1e-2
    assert settled - T_ON < 1.0


def test_estimate_stays_under_half_a_newton_without_a_nudge(arm):
    m, d = arm
    t, _, est, _, _ = run(m, d, push=False, t_end=2 * PERIOD)
    worst = np.linalg.norm(est, axis=1).max()
    print(f"no-nudge estimate worst {worst:.2e} N over two laps")
    assert worst < 0.5


def test_raw_reading_minus_static_weight_is_not_enough_at_the_corners(arm):
    """Control for the test above: dropping the inertial term breaks the 0.5 N bound."""
    m, d = arm
    loop = start_on_rectangle(m, d)
    wrist = WristSensor(m)
    weight = wrist.mass * np.asarray(m.opt.gravity)
    worst = 0.0
    for _ in range(round(PERIOD / m.opt.timestep)):
        track_step(loop)
        f, _ = wrist.raw_world(d)
        worst = max(worst, float(np.linalg.norm(-weight - f)))
    assert worst > 0.5


def test_pinocchio_takes_the_tool_load_out_as_mujoco_does():
    """A real arm's estimate of the push (sim/tool_load.py, Pinocchio and the joint state
    alone) against the force applied in MuJoCo, on a moving, accelerating arm."""
    import mujoco

    from nudge.sim.model import HOME_Q, load_model
    from nudge.sim.tool_load import ToolLoad

    m = load_model()
    d = mujoco.MjData(m)
    load = ToolLoad()
    rng = np.random.default_rng(3)
    fid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, "wrist_force")
    adr = int(m.sensor_adr[fid])
    worst = 0.0
    for _ in range(5):
        d.qpos[:] = HOME_Q + rng.normal(0.0, 0.3, m.nv)
        d.qvel[:] = rng.normal(0.0, 1.0, m.nv)
        d.ctrl[:] = rng.normal(0.0, 5.0, m.nv)
        push = rng.normal(0.0, 20.0, 3)
        apply_tool_force(m, d, push)
        mujoco.mj_forward(m, d)
        reading = d.sensordata[adr:adr + 3].copy()
        estimate = load.external_force(d.qpos.copy(), d.qvel.copy(), d.qacc.copy(), reading)
        worst = max(worst, float(np.abs(estimate - push).max()))
    assert worst < 1e-6
    # the control: the raw reading, rotated, is not the push (weight and inertia in it)
    assert np.abs(load.external_force(d.qpos, d.qvel, d.qacc * 0.0, reading) - push).max() > 0.1
