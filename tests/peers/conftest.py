"""Tests against peer implementations, installed with the `peers` extra.

Without the extra these tests are skipped with the command that installs it. CI sets
NUDGE_PEERS=required, which turns that skip into a failure, so that a broken or missing
install can never pass as green."""

from __future__ import annotations

import importlib
import os
from types import ModuleType

import pytest


def peer(module: str) -> ModuleType:
    """Import a peer library, or skip (fail under NUDGE_PEERS=required) naming the extra."""
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        message = f"{module} is not installed: pip install -e '.[peers]' ({exc})"
        if os.environ.get("NUDGE_PEERS") == "required":
            pytest.fail(message, pytrace=False)
        pytest.skip(message)


@pytest.fixture(scope="session")
def rtb() -> ModuleType:
    """Peter Corke's Robotics Toolbox for Python (roboticstoolbox-python)."""
    return peer("roboticstoolbox")
