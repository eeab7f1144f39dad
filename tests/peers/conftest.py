"""Tests against peer implementations, installed with the `peers` extra (and pyfuzzylite, in
a venv of its own: see `fuzzylite_python`).

Without the extra these tests are skipped with the command that installs it. CI sets
NUDGE_PEERS=required, which turns that skip into a failure, so that a broken or missing
install can never pass as green."""

from __future__ import annotations

import importlib
import os
import subprocess
import sys
from pathlib import Path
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
def rosbags() -> tuple[ModuleType, ModuleType]:
    """rosbags' bag writer and type system (the `bags` extra, for `nudge replay` of bags)."""
    return peer("rosbags.rosbag2"), peer("rosbags.typesys")


@pytest.fixture(scope="session")
def rtb() -> ModuleType:
    """Peter Corke's Robotics Toolbox for Python (roboticstoolbox-python)."""
    return peer("roboticstoolbox")


# pyfuzzylite pins numpy<2, which nudge cannot use: it lives in a venv of its own, made once
# and cached (keyed by its version and this Python's), or named by NUDGE_FLL_PYTHON (.ci/run
# makes one). The test talks to it through tests/peers/fll_engines.py, over JSON.
PYFUZZYLITE = "pyfuzzylite==8.0.6"


def _fll_cache() -> Path:
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    version = f"py{sys.version_info.major}.{sys.version_info.minor}"
    return base / "nudge" / f"{PYFUZZYLITE.replace('==', '-')}-{version}"


def _works(python: Path) -> bool:
    try:
        subprocess.run([str(python), "-c", "import fuzzylite"], check=True,
                       capture_output=True, timeout=60)
    except (OSError, subprocess.SubprocessError):
        return False
    return True


@pytest.fixture(scope="session")
def fuzzylite_python() -> Path:
    """A Python interpreter that imports pyfuzzylite: NUDGE_FLL_PYTHON, else the cached venv,
    made now if missing (pip needs the network once). Skips, or fails under
    NUDGE_PEERS=required, when none can be had."""
    given = os.environ.get("NUDGE_FLL_PYTHON")
    if given:
        if _works(Path(given)):
            return Path(given)
        problem = f"NUDGE_FLL_PYTHON={given} cannot import fuzzylite"
    else:
        venv = _fll_cache()
        python = venv / "bin" / "python"
        if not _works(python):
            try:
                subprocess.run([sys.executable, "-m", "venv", "--clear", str(venv)],
                               check=True, capture_output=True, timeout=120)
                subprocess.run([str(python), "-m", "pip", "install", "--quiet", PYFUZZYLITE],
                               check=True, capture_output=True, timeout=600)
            except (OSError, subprocess.SubprocessError) as error:
                detail = getattr(error, "stderr", b"") or b""
                problem = (f"could not make a venv with {PYFUZZYLITE} in {venv}: {error} "
                           f"{detail.decode(errors='replace')[-300:]}")
            else:
                return python
        else:
            return python
    if os.environ.get("NUDGE_PEERS") == "required":
        pytest.fail(problem, pytrace=False)
    pytest.skip(problem)
