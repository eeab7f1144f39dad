"""What `nudge live` draws over the arm: the path, the tool's trail, impulses, the force being
applied, and an overlay with the network's state, for any MuJoCo scene.

The viewer draws it into its `user_scn` and `set_texts`; `OffscreenView` draws the very
same into an image with MuJoCo's own renderer, so that tests can check the pixels and the
docs' screenshot is what a person sees.

Colours are chosen apart from the arm's greys, the tool's orange and the floor's blue-grey:
the reference path green, the path being left grey (fading out during a blend), the tool's
trail of the last lap blue, detected impulses magenta, the force being applied yellow.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import mujoco
import numpy as np

from nudge.runtime import keys
from nudge.runtime.network import Network

from .model import PATH_NORMAL, PATH_X_AXIS, PATH_Z_AXIS, TOOL_TIP_SITE, path_to_world, site_id

PATH_RGBA = (0.10, 0.80, 0.25, 1.0)
LEAVING_RGBA = (0.55, 0.55, 0.55, 1.0)  # alpha fades with the blend
TRAIL_RGBA = (0.15, 0.45, 1.00, 1.0)
IMPULSE_RGBA = (0.90, 0.10, 0.80, 1.0)
APPLIED_RGBA = (1.00, 0.90, 0.00, 1.0)

PATH_POINTS = 160  # segments drawn per lap


class Events(Protocol):
    """The run's events so far, as the session's event log keeps them."""

    def of_kind(self, kind: str) -> list[dict]: ...
LINE_WIDTH = 0.0035  # [m] radius of the path's capsules
TRAIL_WIDTH = 0.002  # [m] radius of the trail's: a thinner line over the path
TRAIL_LIFT = 0.008  # [m] the trail is drawn this far in front of the plane (to the operator)
APPLIED_LIFT = 0.03  # [m] and the applied force's arrow this far: in front of the tool
ARROW_WIDTH = 0.008  # [m] shaft radius of the force arrows
FORCE_SCALE = 0.01  # [m/N] arrow length per newton: 15 N draws 15 cm
IMPULSE_SECONDS = 4.0  # [s] how long a detected impulse's arrow stays
APPLIED_SHOWN = 0.5  # [N] a force being applied smaller than this draws no arrow
BAR = 20  # characters of a confidence bar
ARROW_DRAWN = 0.5  # MuJoCo draws an arrow over this share of the span mjv_connector gives it

# Named starting views: lookat [m], distance [m], azimuth and elevation [deg] of a free
# camera; "task" faces the path plane from the operator's side (x to the right, z up, as
# in the figures), with the whole path box, the tool and the forearm in view.
CAMERAS: dict[str, tuple[tuple[float, float, float], float, float, float] | None] = {
    "task": ((0.50, 0.0, 0.67), 0.95, 180.0, -8.0),
    "side": ((0.30, 0.0, 0.65), 2.0, -90.0, -10.0),  # from the operator's right
    "top": ((0.40, 0.0, 0.65), 2.0, 180.0, -89.0),
    "stock": None,  # MuJoCo's default free camera
}

Overlay = list[tuple[int, int, str, str]]  # (mjtFont, mjtGridPos, left column, right column)


@dataclass
class _Trail:
    """The tool tip's positions over the last lap, world [m], with their times [s]."""

    points: deque

    def add(self, t: float, xyz: np.ndarray, keep: float) -> None:
        self.points.append((t, xyz))
        while self.points and self.points[0][0] < t - keep:
            self.points.popleft()


class LiveScene:
    """The live view's extra geometry and text, refreshed by `update` (once a frame)."""

    def __init__(self, network: Network, backend, events: Events, *, title: str,
                 help_text: str = "") -> None:
        self.network, self.backend, self.events = network, backend, events
        self.title, self.help_text = title, help_text
        self.site = site_id(backend.m, TOOL_TIP_SITE)
        self.trail = _Trail(deque())
        self.t = 0.0
        self.applying = np.zeros(3)  # [N] world force on the tool besides the script's
        self._drawn_laps: dict[int, tuple[object, np.ndarray]] = {}  # id -> (lap, points)

    # --- state -----------------------------------------------------------------------
    def update(self, t: float, applying: np.ndarray | None = None) -> None:
        """Take the state at simulated time t; `applying` [N, world] is the force a person is
        applying now (drag or keys), drawn as an arrow at the tool."""
        self.t = t
        tip = self.backend.d.site_xpos[self.site].copy()
        self.trail.add(t, tip, self.network.carttraj.traj.period)
        self.applying = np.zeros(3) if applying is None else np.asarray(applying, float)

    def applied_world(self) -> np.ndarray:
        """[N] all the force on the tool now: the script's impulse plus the person's."""
        fx, fz = self.backend.physics.applied
        return fx * PATH_X_AXIS + fz * PATH_Z_AXIS + self.applying

    def recent_impulses(self) -> list[dict]:
        return [e for e in self.events.of_kind("impulse")
                if 0.0 <= self.t - e["t"] <= IMPULSE_SECONDS]

    # --- geometry --------------------------------------------------------------------
    def draw(self, scene: mujoco.MjvScene) -> None:
        """Append this frame's geoms to `scene` (as many as it has room for)."""
        # Arrows first: if the scene is ever full, the path's many segments go, not they.
        for event in self.recent_impulses():
            point = path_to_world(np.array(event["point"]))
            fx, fz = event["force"]
            _arrow(scene, point, fx * PATH_X_AXIS + fz * PATH_Z_AXIS, IMPULSE_RGBA,
                   f"f{event['index']}")
        force = self.applied_world()
        if np.linalg.norm(force) >= APPLIED_SHOWN:  # in front of the tool, not inside it
            tip = self.backend.d.site_xpos[self.site] + APPLIED_LIFT * PATH_NORMAL
            _arrow(scene, tip, force, APPLIED_RGBA, f"{np.linalg.norm(force):.0f} N")
        traj = self.network.carttraj.traj
        leaving = traj.leaving(self.t)
        if leaving is not None:
            lap, progress = leaving
            rgba = (*LEAVING_RGBA[:3], max(0.15, 1.0 - progress))
            _polyline(scene, self._points(lap), rgba, LINE_WIDTH, closed=True)
        _polyline(scene, self._points(traj.lap), PATH_RGBA, LINE_WIDTH, closed=True)
        trail = [p for _, p in self.trail.points]
        if len(trail) > 1:
            step = max(1, len(trail) // 400)
            lifted = np.array(trail[::step]) + TRAIL_LIFT * PATH_NORMAL
            _polyline(scene, lifted, TRAIL_RGBA, TRAIL_WIDTH)

    def _points(self, lap) -> np.ndarray:
        """A lap's path in world [m], sampled once per lap object (laps never change)."""
        cached = self._drawn_laps.get(id(lap))
        if cached is None or cached[0] is not lap:
            if len(self._drawn_laps) > 8:
                self._drawn_laps.clear()
            cached = self._drawn_laps[id(lap)] = (lap, path_to_world(_lap_points(lap)))
        return cached[1]

    # --- text ------------------------------------------------------------------------
    def overlay(self) -> Overlay:
        """The overlay's text boxes: the session and the path (top left), every agent's
        confidence as a bar (top right), the force and the controls (bottom left)."""
        net, traj = self.network, self.network.carttraj.traj
        runner = net.value(keys.RUNNER_UP)
        token = net.value(keys.TOKEN)
        params = "  ".join(f"{name} {traj.params[name] * 100:.1f} cm" for name in traj.uses)
        left = ["session", "time", "shape", "size", "token", "runner-up"]
        right = [Path(self.title).name, f"{self.t:.1f} s", traj.family + (
            "  (changing)" if traj.in_transition(self.t) else ""), params or "-",
            token or "-",
            f"{runner.agent} {runner.confidence:.2f}" if runner is not None else "-"]
        names = sorted(net.agents)
        bars = []
        for name in names:  # signed agents' confidences run from -1 to 1: the bar is |c|
            c = net.value(keys.confidence(name)) or 0.0
            filled = round(BAR * min(abs(c), 1.0))
            bars.append(f"{'#' * filled}{'.' * (BAR - filled)} {c:+5.2f}")
        force = self.applied_world()
        fx, fz = force @ PATH_X_AXIS, force @ PATH_Z_AXIS
        impulses = self.events.of_kind("impulse")
        if impulses:
            last = impulses[-1]
            count = (f"{len(impulses)} impulse{'s' if len(impulses) > 1 else ''}, the last "
                     f"f{last['index']}: {math.hypot(*last['force']):.1f} N at "
                     f"{last['t']:.1f} s")
        else:
            count = "no impulse yet"
        bottom = [f"force on the tool ({fx:+5.1f}, {fz:+5.1f}) N", count]
        if self.help_text:
            bottom.append(self.help_text)
        font = int(mujoco.mjtFont.mjFONT_NORMAL)
        grid = mujoco.mjtGridPos
        return [(font, int(grid.mjGRID_TOPLEFT), "\n".join(left), "\n".join(right)),
                (font, int(grid.mjGRID_TOPRIGHT), "\n".join(names), "\n".join(bars)),
                (font, int(grid.mjGRID_BOTTOMLEFT), "\n".join(bottom), "")]


def set_camera(camera: mujoco.MjvCamera, name: str, m: mujoco.MjModel) -> None:
    """Point a free camera at one of the CAMERAS views."""
    if name not in CAMERAS:
        raise KeyError(f"no camera {name!r}; valid: {', '.join(CAMERAS)}")
    mujoco.mjv_defaultFreeCamera(m, camera)
    view = CAMERAS[name]
    if view is None:
        return
    lookat, distance, azimuth, elevation = view
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = lookat
    camera.distance, camera.azimuth, camera.elevation = distance, azimuth, elevation


def _lap_points(lap) -> np.ndarray:
    """A lap's path as PATH_POINTS points (path coordinates [m])."""
    return lap.state(np.linspace(0.0, lap.period, PATH_POINTS, endpoint=False))[0]


def _add(scene: mujoco.MjvScene) -> mujoco.MjvGeom | None:
    """The next free geom of `scene`, or None when it is full."""
    if scene.ngeom >= scene.maxgeom:
        return None
    geom = scene.geoms[scene.ngeom]
    scene.ngeom += 1
    return geom


def _segment(scene, a: np.ndarray, b: np.ndarray, rgba, width: float,
             kind=mujoco.mjtGeom.mjGEOM_CAPSULE, label: str = "") -> None:
    geom = _add(scene)
    if geom is None:
        return
    mujoco.mjv_initGeom(geom, kind, np.zeros(3), np.zeros(3), np.eye(3).ravel(),
                        np.array(rgba, dtype=np.float32))
    mujoco.mjv_connector(geom, kind, width, a, b)
    geom.label = label


def _polyline(scene, points: np.ndarray, rgba, width: float, *, closed: bool = False) -> None:
    n = len(points)
    for k in range(n if closed else n - 1):
        _segment(scene, points[k], points[(k + 1) % n], rgba, width)


def _arrow(scene, at: np.ndarray, force: np.ndarray, rgba, label: str) -> None:
    """A force arrow whose tail is at `at` [m], FORCE_SCALE m per newton long."""
    at = np.asarray(at, dtype=float)
    _segment(scene, at, at + (FORCE_SCALE / ARROW_DRAWN) * np.asarray(force, dtype=float),
             rgba, ARROW_WIDTH, mujoco.mjtGeom.mjGEOM_ARROW, label)


class OffscreenView:
    """MuJoCo's renderer on an offscreen buffer: the model's scene, a `LiveScene` on top,
    its overlay, as an RGB image. Needs an OpenGL context without a display (MUJOCO_GL=egl
    or osmesa)."""

    def __init__(self, m: mujoco.MjModel, *, width: int = 1280, height: int = 800) -> None:
        self.m, self.width, self.height = m, width, height
        self.gl = mujoco.GLContext(width, height)
        self.gl.make_current()
        self.con = mujoco.MjrContext(m, mujoco.mjtFontScale.mjFONTSCALE_150)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self.con)
        self.scene = mujoco.MjvScene(m, maxgeom=10000)
        self.option = mujoco.MjvOption()
        self.perturb = mujoco.MjvPerturb()
        self.viewport = mujoco.MjrRect(0, 0, width, height)

    def render(self, d: mujoco.MjData, camera: mujoco.MjvCamera,
               live: LiveScene | None = None) -> np.ndarray:
        """(height, width, 3) uint8, top row first."""
        self.gl.make_current()
        mujoco.mjv_updateScene(self.m, d, self.option, self.perturb, camera,
                               mujoco.mjtCatBit.mjCAT_ALL, self.scene)
        if live is not None:
            live.draw(self.scene)
        mujoco.mjr_render(self.viewport, self.scene, self.con)
        if live is not None:
            for font, grid, left, right in live.overlay():
                mujoco.mjr_overlay(font, grid, self.viewport, left, right, self.con)
        rgb = np.empty((self.height, self.width, 3), dtype=np.uint8)
        mujoco.mjr_readPixels(rgb, None, self.viewport, self.con)
        return np.flipud(rgb)

    def close(self) -> None:
        self.con.free()
        self.gl.free()
