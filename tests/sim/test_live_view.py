"""`nudge live` without a person or a display: the live scene rendered offscreen by MuJoCo's
renderer, the drag projected onto the path plane, the arrow keys, and how a session ends.

The scene is checked by its pixels: each thing drawn has a colour of its own, so the test
projects where it should be (the task camera's pinhole model) and looks for that colour
there, with a render before it exists as the control.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import mujoco
import numpy as np
import pytest

from nudge.live_cmd import CAMERA_NAMES, _limit, build
from nudge.runtime import keys
from nudge.sessions.script import parse_script
from nudge.sim import live_scene
from nudge.sim.live_input import KEY_DOWN, KEY_ESCAPE, KEY_UP, KeyNudges, ViewerForce
from nudge.sim.live_scene import LiveScene, OffscreenView, set_camera
from nudge.sim.model import PATH_NORMAL, PATH_X_AXIS, PATH_Z_AXIS, TOOL_BODY, body_id, path_to_world

WIDTH, HEIGHT = 1280, 800  # the size the docs promise is legible
PULL = """start: {shape: triangle, width: 0.30, height: 0.20}
duration: 20
seed: 1
impulses:
  - {near: [0.05, -0.033], after: 1, force: [9, 13], duration: 0.2}
"""


def session(text: str):
    made = build(parse_script(text, name="pull.yaml"), base=Path("."), seed=1, rules=None,
                 noise=0.0)
    return made.network, made.backend, made.events, made.recorder


def pixel(camera: mujoco.MjvCamera, m: mujoco.MjModel, xyz: np.ndarray) -> tuple[int, int]:
    """(column, row) of a world point [m] in a WIDTH x HEIGHT image of a free camera."""
    az, el = math.radians(camera.azimuth), math.radians(camera.elevation)
    forward = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az),
                        math.sin(el)])
    eye = np.array(camera.lookat) - camera.distance * forward
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    r = np.asarray(xyz) - eye
    f = (HEIGHT / 2) / math.tan(math.radians(m.vis.global_.fovy) / 2)
    depth = r @ forward
    return (round(WIDTH / 2 + f * (r @ right) / depth), round(HEIGHT / 2 - f * (r @ up) / depth))


def near(image: np.ndarray, at: tuple[int, int], rgba, *, radius: int = 4) -> bool:
    """Whether a pixel within `radius` of `at` has the hue of `rgba` (any shading)."""
    col, row = at
    patch = image[max(row - radius, 0):row + radius + 1, max(col - radius, 0):col + radius + 1]
    pixels = patch.reshape(-1, 3).astype(float)
    bright = pixels.max(axis=1)
    hue = pixels / np.maximum(bright, 1.0)[:, None]
    target = np.array(rgba[:3]) / max(rgba[:3])
    return bool(((np.abs(hue - target).max(axis=1) < 0.25) & (bright > 60)).any())


@pytest.fixture(scope="module")
def view():
    network, backend, events, _ = session(PULL)
    offscreen = OffscreenView(backend.m, width=WIDTH, height=HEIGHT)
    camera = mujoco.MjvCamera()
    set_camera(camera, "task", backend.m)
    live = LiveScene(network, backend, events, title="pull.yaml", help_text="help")
    frames = {}
    t = 0.0
    for moment in ("before", "after"):  # before the pull, and 0.3 s after it was detected
        end = 0.9 if moment == "before" else math.inf
        while t < end and t < 12.0:
            t += 1 / 60
            network.run_until(t)
            live.update(t)
            detected = events.of_kind("impulse")
            if moment == "after" and detected and end == math.inf:
                end = t + 0.3
        frames[moment] = (offscreen.render(backend.d, camera), offscreen.render(
            backend.d, camera, live))
    yield network, backend, events, live, camera, frames
    offscreen.close()


def test_the_reference_path_is_drawn_where_it_is(view):
    network, backend, _, _, camera, frames = view
    bare, drawn = frames["after"]
    lap = network.carttraj.traj.lap
    points = path_to_world(lap.state(np.linspace(0.0, lap.period, 40, endpoint=False))[0])
    hits = [near(drawn, pixel(camera, backend.m, p), live_scene.PATH_RGBA) for p in points]
    control = [near(bare, pixel(camera, backend.m, p), live_scene.PATH_RGBA) for p in points]
    assert sum(hits) >= 0.8 * len(points)  # a few points hide behind the tool
    assert not any(control)


def test_a_detected_impulse_is_an_arrow_at_its_point(view):
    _, backend, events, _, camera, frames = view
    impulses = events.of_kind("impulse")
    assert len(impulses) == 1
    e = impulses[0]
    point = path_to_world(np.array(e["point"]))
    force = e["force"][0] * PATH_X_AXIS + e["force"][1] * PATH_Z_AXIS
    middle = point + 0.5 * live_scene.FORCE_SCALE * force
    tip = point + 0.9 * live_scene.FORCE_SCALE * force
    for moment, expected in (("before", False), ("after", True)):
        drawn = frames[moment][1]
        for where in (middle, tip):
            assert near(drawn, pixel(camera, backend.m, where), live_scene.IMPULSE_RGBA,
                        radius=6) is expected, (moment, where)


def test_the_overlay_shows_the_state_as_text(view):
    network, _, _, live, _, frames = view
    bare, drawn = frames["after"]
    corner = (slice(0, 120), slice(0, 250))  # the top-left text box
    assert (drawn[corner] > 200).all(axis=2).sum() > 200  # white text
    assert (bare[corner] > 200).all(axis=2).sum() == 0
    (_, _, labels, values), (_, _, agents, bars), _ = live.overlay()
    assert "triangle" in values and "pull.yaml" in values and "token" in labels
    assert agents.split("\n") == sorted(network.agents)
    confidence = network.value(keys.confidence("rectangle"))
    assert f"{confidence:4.2f}" in bars.split("\n")[sorted(network.agents).index("rectangle")]


def drag_session(offset: np.ndarray, *, seconds: float = 0.3):
    """A rectangle run in which the tool is dragged by `offset` [m, world] for `seconds`:
    a quick drag, whose mouse point is already `offset` away from the grabbed point on the
    first frame that sees it."""
    network, backend, events, _ = session("start: {shape: rectangle}\nduration: 20\n")
    told = []
    drag = ViewerForce(backend, report=told.append)
    tool = body_id(backend.m, TOOL_BODY)
    perturb = mujoco.MjvPerturb()
    perturb.localpos[:] = [0.0, 0.0, 0.05]  # grabbed 5 cm down the tool
    grabbed = None
    t = 0.0
    while t < 3.0:
        dragging = 1.0 <= t < 1.0 + seconds
        perturb.select = tool if dragging else 0
        perturb.active = int(mujoco.mjtPertBit.mjPERT_TRANSLATE) if dragging else 0
        if dragging and grabbed is None:
            rot = backend.d.xmat[tool].reshape(3, 3)
            grabbed = backend.d.xpos[tool] + rot @ perturb.localpos
        if dragging:
            perturb.refselpos[:] = grabbed + offset
        drag.take(perturb)
        if dragging:
            assert abs(backend.physics.external[:3] @ PATH_NORMAL) < 1e-12
        t += 1 / 60
        network.run_until(t)
    return events, told


def test_a_drag_out_of_the_plane_lands_in_it_and_is_detected_in_its_direction():
    # 5 cm to the operator's right and 4 cm towards the operator: 10 N in the plane
    events, told = drag_session(0.05 * PATH_X_AXIS + 0.04 * PATH_NORMAL)
    impulses = events.of_kind("impulse")
    assert len(impulses) == 1
    fx, fz = impulses[0]["force"]
    assert abs(math.degrees(math.atan2(fz, fx))) < 5.0
    assert 9.0 < math.hypot(fx, fz) < 10.5  # a held 10 N
    assert len(told) == 1 and "out of the path plane" in told[0]


def test_the_default_drag_scale_is_gentle():
    """About 10 N for a 50 px drag at the task camera in an 800 px high window."""
    m = mujoco.MjModel.from_xml_string("<mujoco/>")
    distance = live_scene.CAMERAS["task"][1]
    metres = 50 * 2 * distance * math.tan(math.radians(m.vis.global_.fovy) / 2) / 800
    from nudge.sim.live_input import DRAG_STIFFNESS

    assert 8.0 <= DRAG_STIFFNESS * metres <= 12.0


@pytest.mark.parametrize(("key", "sign"), [(KEY_UP, 1.0), (KEY_DOWN, -1.0)])
def test_an_arrow_key_is_a_nudge_in_its_direction(key, sign):
    network, backend, events, _ = session("start: {shape: rectangle}\nduration: 20\n")
    nudges = KeyNudges()
    backend.physics.person = nudges.force  # as nudge live wires it: every physics step
    assert not nudges.press(KEY_ESCAPE)  # not an arrow key
    network.run_until(1.0)
    assert nudges.press(key)
    network.run_until(3.0)
    impulses = events.of_kind("impulse")
    assert len(impulses) == 1
    fx, fz = impulses[0]["force"]
    # a 15 N half-sine, its mean over the window the detector keeps (above 3 N / 1.5 N)
    assert abs(fx) < 0.5 and 9.5 < sign * fz < 11.5
    assert 0.25 < impulses[0]["duration"] < 0.3


def test_a_sessions_end_follows_the_script_unless_told_otherwise():
    script = parse_script("start: {shape: rectangle}\nduration: 48\n")

    def args(**given):
        base = {"duration": None, "forever": False, "script": Path("s.yaml")}
        return argparse.Namespace(**{**base, **given})

    assert _limit(args(), script) == 48
    assert _limit(args(forever=True), script) is None
    assert _limit(args(duration=5.0, forever=True), script) == 5.0
    assert _limit(args(script=None), script) is None  # --shape ...: until closed


def test_the_command_knows_every_camera():
    assert tuple(live_scene.CAMERAS) == CAMERA_NAMES
    m = mujoco.MjModel.from_xml_string("<mujoco/>")
    camera = mujoco.MjvCamera()
    set_camera(camera, "task", m)
    assert camera.azimuth == 180.0  # from the operator's side: path x to the right
    with pytest.raises(KeyError, match="valid: task"):
        set_camera(camera, "nowhere", m)


class StandInViewer:
    """What `nudge live` uses of `mujoco.viewer.launch_passive`'s handle, without a window:
    a stand-in for MuJoCo's viewer (not for any code of ours). `on_sync(n, viewer)` plays
    the person at the n-th sync."""

    def __init__(self, m, d, key_callback, on_sync) -> None:
        import threading

        self.m, self.d, self.key_callback, self.on_sync = m, d, key_callback, on_sync
        self.perturb, self.cam = mujoco.MjvPerturb(), mujoco.MjvCamera()
        self.user_scn = mujoco.MjvScene(m, maxgeom=10000)
        self.texts, self.syncs, self.running = [], 0, True
        self._lock = threading.Lock()
        self.lock = lambda: self._lock  # a context manager, as the viewer's is

    def is_running(self) -> bool:
        return self.running

    def set_texts(self, texts) -> None:
        with self._lock:
            self.texts = list(texts)

    def sync(self) -> None:
        self.syncs += 1
        self.on_sync(self.syncs, self)

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.running = False


def live_args(tmp_path, **given) -> argparse.Namespace:
    base = {"duration": None, "forever": False, "script": Path("pull.yaml"), "camera": "task",
            "drag_stiffness": 200.0, "drag": "handle", "out": tmp_path / "run",
            "no_plot": False}
    return argparse.Namespace(**{**base, **given})


def run_live(monkeypatch, tmp_path, text: str, on_sync, **given):
    import mujoco.viewer

    from nudge.live_cmd import _session

    made = {}

    def launch_passive(m, d, *, key_callback=None, **_):
        made["viewer"] = StandInViewer(m, d, key_callback, on_sync)
        return made["viewer"]

    monkeypatch.setattr(mujoco.viewer, "launch_passive", launch_passive)
    script = parse_script(text, name="pull.yaml")
    args = live_args(tmp_path, **given)
    made_session = build(script, base=Path("."), seed=1, rules=None, noise=0.0, out=args.out)
    code = _session(args, script, made_session)
    return code, made["viewer"], made_session.events, made_session.backend


def test_a_live_session_draws_its_scene_and_ends_with_its_script(monkeypatch, tmp_path):
    code, viewer, log, _ = run_live(monkeypatch, tmp_path,
                                    "start: {shape: triangle}\nduration: 1\n",
                                    lambda n, v: None)
    assert code == 0
    assert log.of_kind("end")[-1]["reason"] == "duration"
    assert viewer.user_scn.ngeom > live_scene.PATH_POINTS  # the path and the trail
    assert any("pull.yaml" in right for _, _, _, right in viewer.texts)
    assert viewer.cam.azimuth == live_scene.CAMERAS["task"][2]
    assert (tmp_path / "run" / "figure.png").stat().st_size > 10_000
    assert (tmp_path / "run" / "events.jsonl").read_text().count('"reason": "duration"') == 1


def test_escape_ends_a_session_that_would_go_on(monkeypatch, tmp_path):
    def press_escape(n, viewer):
        if n == 5:
            viewer.key_callback(KEY_ESCAPE)

    code, viewer, log, _ = run_live(monkeypatch, tmp_path, PULL, press_escape, forever=True,
                                    no_plot=True)
    assert code == 0 and viewer.syncs == 5
    assert log.of_kind("end")[-1]["reason"] == "escape"


def test_the_viewers_reset_is_undone(monkeypatch, tmp_path, capsys):
    """Backspace in MuJoCo's viewer rewinds the data to the model's zero pose; the arm must
    go on from where it was."""
    def reset_then_stop(n, viewer):
        if n == 20:
            mujoco.mj_resetData(viewer.m, viewer.d)
        if n == 40:
            viewer.key_callback(KEY_ESCAPE)

    code, _, log, backend = run_live(monkeypatch, tmp_path, PULL, reset_then_stop,
                                     forever=True, no_plot=True)
    assert code == 0
    assert "reset (Backspace) is undone" in capsys.readouterr().out
    assert abs(backend.d.time - backend.physics.time) < 1e-9
    assert np.linalg.norm(backend.position - backend.reference) < 1e-3


def test_sigterm_ends_a_live_session_with_its_run_written(monkeypatch, tmp_path):
    """SIGTERM (a desktop logging out, `kill`) during `nudge live`: the streamed run is put in
    place, whole, with an end event that says why, and the exit code is 128 + 15."""
    import os
    import signal

    def terminate(n, viewer):
        if n == 20:
            os.kill(os.getpid(), signal.SIGTERM)

    code, _, log, _ = run_live(monkeypatch, tmp_path, PULL, terminate, forever=True,
                               no_plot=True)
    assert code == 143
    lines = (tmp_path / "run" / "events.jsonl").read_text().splitlines()
    assert '"kind": "start"' in lines[0] and '"reason": "interrupted"' in lines[-1]
    assert len(lines) == len(log.events)
    rows = (tmp_path / "run" / "trace.csv").read_text().splitlines()
    assert len(rows) > 5 and not list(tmp_path.glob(".run.partial-*"))
