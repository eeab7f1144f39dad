"""The MuJoCo backend as `nudge sim --backend mujoco` runs it: real MuJoCo, short runs.

Each run goes through `parse_script` + `run_script`, so the whole network is in the loop.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import mujoco
import numpy as np
import pytest

from nudge.dsl import load_program
from nudge.rules import rules_dir
from nudge.runtime import keys
from nudge.runtime.blackboard import UndeclaredKeyError
from nudge.runtime.carttraj import CartTraj
from nudge.runtime.network import Network
from nudge.sessions.operator import ScriptedOperator
from nudge.sessions.script import parse_script
from nudge.sessions.session import DEFAULT_BACKEND, run_script
from nudge.sim import arm_board as ab
from nudge.sim import mujoco_backend as mb
from nudge.sim import physics_agent
from nudge.sim.dynamics import MujocoDynamics
from nudge.sim.model import TOOL_BODY, body_id, path_to_world
from nudge.sim.wrist import WristSensor

# the paths these tests were written for (the rule files' defaults are larger)
SMALL = {"width": 0.20, "height": 0.15, "thickness": 0.04}

TOP_PUSH = """start: {shape: rectangle}
duration: 5.6
impulses:
  - {near: [0.05, 0.10], force: [0, 15], duration: 0.3}
"""


def run(text: str, **kwargs):
    return run_script(parse_script(text), backend="mujoco", **kwargs)


def trace(result) -> tuple[np.ndarray, np.ndarray]:
    """Times [s] and tip-to-reference distances [m] from the trace."""
    rows = np.array([row[:5] for row in result.trace.rows], dtype=float)
    return rows[:, 0], np.linalg.norm(rows[:, 1:3] - rows[:, 3:5], axis=1)


@pytest.fixture(scope="module")
def pushed():
    """A rectangle run with a 15 N, 0.3 s half-sine push up on the top side."""
    return run(TOP_PUSH)


def test_mujoco_is_the_default_backend():
    assert DEFAULT_BACKEND == "mujoco"


def test_arm_starts_on_the_reference_at_its_velocity_with_a_torque():
    traj = CartTraj("rectangle", width=0.30, height=0.20, period=8.0)
    network = Network(load_program([rules_dir()]), start_shape="rectangle", traj=traj)
    backend = mb.MujocoBackend(network, ScriptedOperator(()))
    p0, v0, _ = traj.reference(0.0)
    np.testing.assert_allclose(backend.d.qpos, backend.start_q)
    dyn = MujocoDynamics(backend.m)
    np.testing.assert_allclose(dyn.tool_tip_position(backend.start_q), path_to_world(p0),
                               atol=1e-9)
    twist = dyn.tool_jacobian(backend.start_q) @ backend.d.qvel
    np.testing.assert_allclose(twist, np.r_[ab.AXES @ v0, 0, 0, 0], atol=1e-12)
    np.testing.assert_allclose(backend.position, p0, atol=1e-9)
    for key in (ab.ARM_TORQUE, ab.OS_SLOW, ab.OS_VELOCITY, keys.EE_VELOCITY):
        assert network.value(key) is not None, key  # primed before the first step
    np.testing.assert_allclose(network.value(keys.EE_VELOCITY), v0, atol=1e-12)


def test_tool_tracks_the_reference_on_a_short_run():
    result = run("start: {shape: rectangle}\nduration: 3\n")
    t, err = trace(result)
    rms = math.sqrt(float(np.mean(err[t >= 1.0] ** 2)))
    print(f"\nrectangle 3 s: RMS {rms * 1e3:.3f} mm after 1 s, first sample {err[0] * 1e3:.3f} mm,"
          f" worst in the first second {err[t < 1.0].max() * 1e3:.3f} mm")
    assert rms < 2e-3
    assert err[t < 1.0].max() < 1e-3  # no start transient to speak of


def test_push_on_the_top_side_is_detected_once_with_its_force(pushed):
    impulses = pushed.events.of_kind("impulse")
    assert len(impulses) == 1
    event = impulses[0]
    operator = pushed.backend.physics.operator
    ts = np.linspace(event["t_start"], event["t"], 2001)
    applied = np.mean([operator.applied(s) for s in ts], axis=0)
    detected = np.array(event["force"])
    error = abs(np.linalg.norm(detected) / np.linalg.norm(applied) - 1.0)
    angle = math.degrees(math.atan2(detected[0], detected[1]))  # from straight up
    print(f"\ntop push: detected {detected} N, applied over the window {applied} N, "
          f"error {error * 100:.2f} %, direction {angle:+.3f} deg")
    assert error < 0.10
    assert abs(angle) < 5.0
    assert event["features"]["side"] == "top"


def test_push_deflects_the_tool_and_it_comes_back(pushed):
    start = pushed.backend.physics.operator.fired[0][1]
    t, err = trace(pushed)
    end = start + 0.3
    during = (t >= start) & (t <= end)
    print(f"\ntop push: peak deflection {err[during].max() * 1e3:.3f} mm, "
          f"{err[t >= end + 0.1].max() * 1e3:.3f} mm at most from 0.1 s after the push")
    assert 0.3e-3 < err[during].max() < 5e-3  # it gives, a little
    assert err[t >= end + 0.1].max() < 1e-3  # and is back within 1 mm well inside 1 s
    assert t[-1] > end + 0.6


def test_agents_are_separate_blackboard_clients():
    backend = run("start: {shape: rectangle}\nduration: 0.01\n").backend
    agents = backend.tasks()
    assert [a.name for a in agents] == ["physics", "velos", "osslow", "osppos"]
    assert [a.period for a in agents] == [0.001, 0.001, 0.01, 0.001]
    assert len({id(a.client) for a in agents}) == 4
    with pytest.raises(UndeclaredKeyError, match="agent 'osppos' may not write 'arm.state'"):
        backend.osppos.client.set(ab.ARM_STATE, None)
    with pytest.raises(UndeclaredKeyError, match="may not write 'arm.torque'"):
        backend.physics.client.set(ab.ARM_TORQUE, np.zeros(6))
    with pytest.raises(UndeclaredKeyError, match="may not read 'reference'"):
        backend.velos.client.get(keys.REFERENCE)
    with pytest.raises(UndeclaredKeyError, match="may not read 'os.velocity'"):
        backend.osslow.client.get(ab.OS_VELOCITY)


def test_agents_publish_their_keys():
    result = run("start: {shape: rectangle}\nduration: 0.05\n")
    board = result.network.board.snapshot()
    writers = {key: board[key].writer for key in (
        ab.ARM_STATE, keys.EE_POSITION, keys.WRENCH, ab.OS_SLOW, ab.OS_VELOCITY,
        keys.EE_VELOCITY, ab.ARM_TORQUE)}
    assert writers == {ab.ARM_STATE: "physics", keys.EE_POSITION: "physics",
                       keys.WRENCH: "physics", ab.OS_SLOW: "osslow", ab.OS_VELOCITY: "velos",
                       keys.EE_VELOCITY: "velos", ab.ARM_TORQUE: "osppos"}
    assert board[ab.ARM_STATE].t == pytest.approx(0.05)
    state, d, site = board[ab.ARM_STATE].value, result.backend.d, result.backend.physics.site
    for published, now in ((state.q, d.qpos), (state.qdot, d.qvel), (state.pos, d.site_xpos[site]),
                           (state.rot, d.site_xmat[site].reshape(3, 3))):
        np.testing.assert_array_equal(published, now)  # the state at the last step: copies
        assert not np.shares_memory(published, now)
    np.testing.assert_allclose(board[keys.WRENCH].value, 0.0, atol=1e-9)  # nobody pushes


def test_same_script_and_seed_give_identical_bytes():
    text = """start: {shape: rectangle}
duration: 1.5
noise: 0.3
impulses:
  - {at: 0.5, force: [12, 9], duration: 0.3}
"""
    a, b = run(text, seed=4), run(text, seed=4)
    assert a.events.dumps() == b.events.dumps()
    assert a.trace.dumps() == b.trace.dumps()
    assert len(a.events.of_kind("impulse")) == 1
    c = run(text, seed=5)
    assert c.trace.dumps() != a.trace.dumps()  # the noise is seeded


def test_force_wrist_equals_the_wrist_sensor(pushed):
    backend = pushed.backend
    reference = WristSensor(backend.m).update(backend.d)
    np.testing.assert_allclose(backend.physics.sensor.update_force(), reference, atol=1e-12)
    # and while pushed: a fresh run stopped in the middle of the push
    mid = run(TOP_PUSH.replace("duration: 5.6", "duration: 4.75")).backend
    force = mid.physics.sensor.update_force().copy()
    assert np.linalg.norm(force) > 5.0
    np.testing.assert_allclose(force, WristSensor(mid.m).update(mid.d), atol=1e-9)


def test_viewer_drag_reaches_the_wrist_sensor():
    from nudge.live_cmd import build
    from nudge.sim.live_input import ViewerForce

    script = parse_script("start: {shape: rectangle}\nduration: 60\n")
    made = build(script, base=Path("."), seed=0, rules=None, noise=0.0)
    network, backend = made.network, made.backend
    drag = ViewerForce(backend, stiffness=1000.0)
    tool = body_id(backend.m, TOOL_BODY)
    perturb = mujoco.MjvPerturb()
    perturb.select = tool
    perturb.active = int(mujoco.mjtPertBit.mjPERT_TRANSLATE)
    perturb.refselpos[:] = backend.d.xpos[tool]
    drag.take(perturb)  # the drag starts here
    perturb.refselpos[:] = backend.d.xpos[tool] + np.array([0.0, 0.0, 0.015])  # 1.5 cm up
    backend.d.xfrc_applied[3] = [50, 0, 0, 0, 0, 0]  # what the viewer wrote is not used
    drag.take(perturb)
    np.testing.assert_allclose(backend.physics.external[:3], [0.0, 0.0, 15.0])
    assert not backend.d.xfrc_applied.any()
    network.run_until(0.2)
    np.testing.assert_allclose(network.value(keys.WRENCH), [0.0, 15.0], atol=1e-6)


def _nudge(*args: str, env: dict) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "nudge.cli", *args], capture_output=True,
                          text=True, env=env, timeout=120, check=False)


def test_live_without_a_display_says_so_and_exits_2():
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    done = _nudge("live", "--shape", "rectangle", env=env)
    assert done.returncode == 2, done.stderr
    assert "no display" in done.stderr
    assert "Traceback" not in done.stderr + done.stdout


def test_live_with_a_display_that_cannot_open_exits_2():
    env = {k: v for k, v in os.environ.items() if k != "WAYLAND_DISPLAY"}
    env["DISPLAY"] = ":987"  # no X server there
    done = _nudge("live", env=env)
    assert done.returncode == 2, done.stderr
    assert "cannot open a window" in done.stderr
    assert "Traceback" not in done.stderr + done.stdout


def test_backend_imports_without_a_display_or_the_viewer():
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    code = ("import sys, nudge.sim.mujoco_backend, nudge.live_cmd; "
            "print('mujoco.viewer' in sys.modules)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=env, timeout=60, check=False)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "False"


def test_wrench_noise_drawn_in_chunks_is_the_noise_of_one_draw_a_step():
    """The physics draws its noise NOISE_CHUNK values at a time; the values must be those
    that `rng.normal(0, noise, 2)` each step gives (the recorded runs depend on them)."""
    stub = SimpleNamespace(rng=np.random.default_rng(7), noise=0.3, _noise_drawn=[],
                           _noise_next=0)
    steps = physics_agent.NOISE_CHUNK + 100  # over a chunk's end
    got = [physics_agent.PhysicsAgent._noise(stub) for _ in range(steps)]
    rng = np.random.default_rng(7)
    assert got == [tuple(rng.normal(0.0, 0.3, 2).tolist()) for _ in range(steps)]
