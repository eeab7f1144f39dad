"""Settings for the whole test run, applied before any test module imports MuJoCo."""

from __future__ import annotations

import os

# Offscreen rendering (tests/sim/test_live_view.py) without a display: MuJoCo picks its
# OpenGL platform when it is first imported, so this has to come first. EGL with Mesa's
# software renderer needs no GPU and no X server.
os.environ.setdefault("MUJOCO_GL", "egl")
