"""Fixtures of the simulated-robot tests."""

from __future__ import annotations

import mujoco
import pytest

from nudge.sim.model import load_model


@pytest.fixture
def arm() -> tuple[mujoco.MjModel, mujoco.MjData]:
    """A fresh PUMA 560 model and data."""
    m = load_model()
    return m, mujoco.MjData(m)
