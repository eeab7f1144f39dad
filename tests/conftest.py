"""Settings for the whole test run, applied before any test module imports MuJoCo."""

from __future__ import annotations

import os
import tempfile

# Offscreen rendering (tests/sim/test_live_view.py) without a display: MuJoCo picks its
# OpenGL platform when it is first imported, so this has to come first. EGL with Mesa's
# software renderer needs no GPU and no X server.
os.environ.setdefault("MUJOCO_GL", "egl")

# A fresh cache folder for the run (the built parser, kept syntax trees): the first parse of
# every text goes through the real grammar, later ones through the cache, as for a user.
if "NUDGE_CACHE_DIR" not in os.environ:
    os.environ["NUDGE_CACHE_DIR"] = tempfile.mkdtemp(prefix="nudge-test-cache-")
