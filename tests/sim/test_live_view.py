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

from nudge.live_cmd import (
    CAMERA_NAMES,
    KEY_DOWN,
    KEY_ESCAPE,
    KEY_UP,
    KeyNudges,
    ViewerForce,
    _limit,
    build,
)
from nudge.runtime import keys
from nudge.sim import live_scene
from nudge.sim.live_scene import LiveScene, OffscreenView, set_camera
from nudge.sim.model import PATH_NORMAL, PATH_X_AXIS, PATH_Z_AXIS, TOOL_BODY, body_id, path_to_world
from nudge.sim.script import parse_script

WIDTH, HEIGHT = 1280, 800  # the size the docs promise is legible
PULL = """start: {shape: triangle, width: 0.30, height: 0.20}
duration: 20
seed: 1
impulses:
  - {near: [0.05, -0.033], after: 1, force: [9, 13], duration: 0.2}
"""


def session(text: str):
    return build(parse_script(text, name="pull.yaml"), base=Path("."), seed=1, rules=None,
                 noise=0.0)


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
    """A rectangle run in which the tool is dragged by `offset` [m, world] for `seconds`."""
    network, backend, events, _ = session("start: {shape: rectangle}\nduration: 20\n")
    told = []
    drag = ViewerForce(backend, report=told.append)
    tool = body_id(backend.m, TOOL_BODY)
    perturb = mujoco.MjvPerturb()
    t = 0.0
    while t < 3.0:
        dragging = 1.0 <= t < 1.0 + seconds
        perturb.select = tool if dragging else 0
        perturb.active = int(mujoco.mjtPertBit.mjPERT_TRANSLATE) if dragging else 0
        if dragging and drag.anchor is None:
            perturb.refselpos[:] = backend.d.xpos[tool]
            drag.take(perturb)  # the drag starts here
        perturb.refselpos[:] = (drag.anchor if drag.anchor is not None else 0.0) + offset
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
    from nudge.live_cmd import DRAG_STIFFNESS

    assert 8.0 <= DRAG_STIFFNESS * metres <= 12.0


@pytest.mark.parametrize(("key", "sign"), [(KEY_UP, 1.0), (KEY_DOWN, -1.0)])
def test_an_arrow_key_is_a_nudge_in_its_direction(key, sign):
    network, backend, events, _ = session("start: {shape: rectangle}\nduration: 20\n")
    nudges = KeyNudges()
    backend.physics.external_enabled = True
    assert not nudges.press(KEY_ESCAPE)  # not an arrow key
    t = 0.0
    while t < 3.0:
        if abs(t - 1.0) < 1e-9 or (t < 1.0 <= t + 1 / 60):
            assert nudges.press(key)
        fx, fz = nudges.force(t)
        backend.physics.external[:3] = fx * PATH_X_AXIS + fz * PATH_Z_AXIS
        t += 1 / 60
        network.run_until(t)
    impulses = events.of_kind("impulse")
    assert len(impulses) == 1
    fx, fz = impulses[0]["force"]
    assert abs(fx) < 0.5 and sign * fz > 5.0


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
