"""The package installs like one: a wheel built from this tree, installed into a fresh venv,
runs `nudge examples` and a `nudge sim` of an installed example from an unrelated folder.

The wheel is built without build isolation (the dev extra brings setuptools>=77) and
installed with --no-deps; the fresh venv reaches the project venv's dependencies (numpy,
MuJoCo, ...) through a .pth line, which adds that folder to sys.path without running its
own .pth files, so the project's editable install stays out of it. No network is used.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SKIP = shutil.ignore_patterns(".git", ".venv*", "runs", "out", "build", "dist", "*.egg-info",
                              "__pycache__", ".pytest_cache", ".ruff_cache", ".hypothesis",
                              "MUJOCO_LOG.TXT", "benches", "docs", "tests")

pytestmark = pytest.mark.slow


def _run(args: list[str], cwd: Path, timeout: float = 120) -> subprocess.CompletedProcess:
    done = subprocess.run(args, cwd=cwd, capture_output=True, text=True, timeout=timeout,
                          env={"PATH": "/usr/bin:/bin", "HOME": str(cwd),
                               "MUJOCO_GL": "egl", "MPLBACKEND": "Agg"})
    assert done.returncode == 0, f"{' '.join(args)}\n{done.stdout[-1500:]}\n{done.stderr[-1500:]}"
    return done


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> Path:
    """The bin folder of a fresh venv holding only the wheel (and a path to the deps)."""
    base = tmp_path_factory.mktemp("packaging")
    source = base / "source"
    shutil.copytree(ROOT, source, ignore=SKIP)  # README.md stays: it is the long description
    _run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "--no-build-isolation",
          "--wheel-dir", str(base / "dist"), str(source)], base, timeout=180)
    wheels = list((base / "dist").glob("*.whl"))
    assert [w.name for w in wheels] == ["nudge_cobot-0.1.0-py3-none-any.whl"]
    with zipfile.ZipFile(wheels[0]) as wheel:
        names = wheel.namelist()
        metadata = wheel.read("nudge_cobot-0.1.0.dist-info/METADATA").decode()
    assert "nudge/examples/figure6.yaml" in names and "nudge/__main__.py" in names
    assert "nudge_cobot-0.1.0.dist-info/licenses/LICENSE" in names
    assert "License-Expression: MIT" in metadata and "Name: nudge-cobot" in metadata
    venv = base / "venv"
    _run([sys.executable, "-m", "venv", str(venv)], base)
    python = venv / "bin" / "python"
    site = _run([str(python), "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                base).stdout.strip()
    (Path(site) / "project_dependencies.pth").write_text(sysconfig.get_path("purelib") + "\n")
    _run([str(python), "-m", "pip", "install", "--quiet", "--no-deps", "--no-index",
          str(wheels[0])], base)
    return venv / "bin"


def test_wheel_runs_its_examples_from_an_unrelated_folder(installed: Path, tmp_path: Path
                                                          ) -> None:
    where = _run([str(installed / "python"), "-c",
                  "import nudge, nudge.examples; print(nudge.__file__)"], tmp_path).stdout
    assert where.startswith(str(installed.parent)), where  # the wheel's, not the checkout's
    listing = _run([str(installed / "nudge"), "examples"], tmp_path)
    assert "figure6.yaml" in listing.stdout and "triangle -> rectangle" in listing.stdout
    folder = Path(_run([str(installed / "nudge"), "examples", "--path"], tmp_path).stdout.strip())
    assert folder.is_relative_to(installed.parent) and (folder / "width.yaml").is_file()
    copied = _run([str(installed / "python"), "-m", "nudge", "examples", "--copy", "ex"],
                  tmp_path)
    assert "copied" in copied.stdout and (tmp_path / "ex" / "gestures").is_dir()
    run = _run([str(installed / "nudge"), "sim", str(folder / "width.yaml"), "--backend",
                "kinematic", "--out", "run"], tmp_path, timeout=120)
    assert "width" in run.stdout and (tmp_path / "run" / "figure.png").is_file()
    again = _run([str(installed / "nudge"), "sim", "ex/figure6.yaml", "--backend", "kinematic",
                  "--no-plot"], tmp_path, timeout=120)
    assert "triangle -> triangle" in again.stdout
