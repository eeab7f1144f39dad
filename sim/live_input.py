"""A person at the live viewer, as forces on the tool: the mouse's drag (`ViewerForce`) and
the arrow keys' nudges (`KeyNudges`), for `nudge live`.

Both end up on the tool, where the wrist sensor feels them, as a person's hand would: the
drag through the physics agent's `external` force, the keys through its `person` hook.
"""

from __future__ import annotations

import math

import numpy as np

DRAG_STIFFNESS = 200.0  # [N/m] of a drag: 5 cm (50 px at the task camera) gives 10 N
DRAG_MODES = ("handle", "spring")
OUT_OF_PLANE = 1.0  # [N] a dropped out-of-plane part above this is reported (once)
KEY_FORCE = 15.0  # [N] peak of an arrow key's nudge
KEY_DURATION = 0.3  # [s] its length (a half-sine)
# GLFW key codes the viewer passes to key_callback
KEY_ESCAPE, KEY_RIGHT, KEY_LEFT, KEY_DOWN, KEY_UP, KEY_HOME = 256, 262, 263, 264, 265, 268
KEY_DIRECTIONS = {KEY_RIGHT: (1.0, 0.0), KEY_LEFT: (-1.0, 0.0), KEY_UP: (0.0, 1.0),
                  KEY_DOWN: (0.0, -1.0)}  # path coordinates: x to the right, z up


class ViewerForce:
    """Turns the viewer's Ctrl+right-drag into a force on the tool for the physics agent.

    Two readings of a drag, both ending up on the tool (where the wrist sensor sees them):

    - "handle" (default): the drag is a force handle, F = stiffness * (mouse point - where
      the drag started), whichever body was picked. The viewer's own force is a damped
      spring to a mouse point fixed in space: with the tool moving on at 0.12 m/s its
      damping alone pushes 12 N against the travel, and the spring stretches 4 cm in a
      0.3 s nudge, so every drag would read as a pull backwards along the path.
    - "spring": the force the viewer wrote into `xfrc_applied` (mjv_applyPerturbForce: a
      spring of vis.map.stiffness times the effective mass at the picked point, critically
      damped), rescaled to `stiffness` and moved to the tool.

    Either way the force is projected onto the path plane: the perception reads only the
    in-plane part, and a push along the plane's normal would move the arm off its path
    without telling the network anything. The first time a drag loses more than
    OUT_OF_PLANE newtons that way, it says so once (`report`, print by default).

    Ctrl+left-drag (rotation) on the tool passes its torque through in both modes."""

    def __init__(self, backend, *, stiffness: float = DRAG_STIFFNESS,
                 mode: str = "handle", report=print) -> None:
        from nudge.sim.model import PATH_NORMAL, TOOL_BODY, body_id

        if mode not in DRAG_MODES:
            raise ValueError(f"drag mode {mode!r}; valid: {', '.join(DRAG_MODES)}")
        self.m, self.d = backend.m, backend.d
        self.physics = backend.physics
        self.physics.external_enabled = True  # the viewer's drag arrives through `external`
        self.tool = body_id(self.m, TOOL_BODY)
        self.stiffness = stiffness  # [N/m]
        self.mode = mode
        self.anchor: np.ndarray | None = None  # [m] mouse point when the drag started
        self.normal = PATH_NORMAL
        self.report = report
        self.dropped = 0.0  # [N] the out-of-plane part left out of the latest drag force
        self._told = False

    def take(self, perturb) -> None:
        """Call right after viewer.sync(): move what it wrote to the physics agent."""
        import mujoco

        xfrc = self.d.xfrc_applied
        external = self.physics.external
        external[:] = 0.0
        sel = int(perturb.select)
        active = int(perturb.active) | int(perturb.active2)
        translating = 0 < sel < self.m.nbody and active & mujoco.mjtPertBit.mjPERT_TRANSLATE
        if not translating:
            self.anchor = None
        elif self.mode == "handle":
            if self.anchor is None:  # the grabbed point, not the mouse: a quick drag may
                # already have moved the mouse point by the first frame that sees it
                self.anchor = self.d.xpos[sel] + self.d.xmat[sel].reshape(3, 3) @ np.array(
                    perturb.localpos, dtype=float)
            external[:3] = self.stiffness * (perturb.refselpos - self.anchor)
        else:
            spring = self.m.vis.map.stiffness * max(float(perturb.localmass), 1e-9)
            external[:3] = xfrc[sel, :3] * (self.stiffness / spring)
        out_of_plane = float(external[:3] @ self.normal)
        external[:3] -= out_of_plane * self.normal
        self.dropped = abs(out_of_plane)
        if self.dropped > OUT_OF_PLANE and not self._told:
            self._told = True
            self.report(f"live: the drag pushed {self.dropped:.0f} N out of the path plane; "
                        "only its in-plane part is applied (the network reads nothing else). "
                        "Drag across the screen at the task camera to stay in the plane.")
        if sel == self.tool and active & mujoco.mjtPertBit.mjPERT_ROTATE:
            external[3:] = xfrc[sel, 3:]
        xfrc[:] = 0.0  # the physics agent writes the tool's row every step

    @property
    def force(self) -> np.ndarray:
        """[N] the drag's force on the tool now, world frame (after projection)."""
        return self.physics.external[:3]


class KeyNudges:
    """Arrow keys as nudges: each press starts a KEY_FORCE, KEY_DURATION half-sine at the tool
    in its direction (path coordinates: right, left, up, down), on top of the drag's force.

    `press` may be called from the viewer's UI thread; `force` is the physics agent's
    `person` hook, called every physics step, so the half-sine is the same at any frame
    rate."""

    def __init__(self) -> None:
        import threading  # here, not at the top: every `nudge` command imports this module
        self._queue: list[tuple[float, float]] = []  # directions pressed, not yet started
        self._lock = threading.Lock()
        self.active: list[tuple[float, tuple[float, float]]] = []  # (start [s], direction)

    def press(self, key: int) -> bool:
        """Queue the nudge of an arrow key; False for any other key."""
        direction = KEY_DIRECTIONS.get(key)
        if direction is None:
            return False
        with self._lock:
            self._queue.append(direction)
        return True

    def force(self, t: float) -> tuple[float, float]:
        """[N] the keys' force at simulated time t, path coordinates (fx, fz)."""
        if not (self._queue or self.active):  # the usual case, at 1 kHz: nothing to do
            return 0.0, 0.0
        if self._queue:
            with self._lock:
                self.active.extend((t, d) for d in self._queue)
                self._queue.clear()
        if any(t - t0 > KEY_DURATION for t0, _ in self.active):
            self.active = [(t0, d) for t0, d in self.active if t - t0 <= KEY_DURATION]
        fx = fz = 0.0
        for t0, (dx, dz) in self.active:
            scale = KEY_FORCE * math.sin(math.pi * min(max((t - t0) / KEY_DURATION, 0.0), 1.0))
            fx, fz = fx + scale * dx, fz + scale * dz
        return fx, fz
