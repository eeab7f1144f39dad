"""Every example's events.jsonl, byte for byte, against the one recorded before the speed
work of issue 11: a faster loop must make the same decisions, at the same times, with the
same features.

The recorded files are under tests/sessions/golden/, one per example and backend. A change that
is meant to alter behaviour re-records them with

    NUDGE_REGOLD=1 python -m pytest tests/sessions/test_golden_events.py

and the diff of tests/sessions/golden/ shows, in review, every decision it moved.
"""

from __future__ import annotations

import difflib
import os
from pathlib import Path

import pytest

from nudge.cli import main

ROOT = Path(__file__).resolve().parents[2]
GOLDEN = Path(__file__).parent / "golden"
SCRIPTS = sorted(p.relative_to(ROOT).as_posix() for p in (ROOT / "examples").rglob("*.yaml"))
# The arm's physics costs about 20x more than the kinematic plant: it replays the
# top-level examples, the kinematic plant every script.
CASES = [(script, "kinematic") for script in SCRIPTS] + [
    (script, "mujoco") for script in SCRIPTS if script.count("/") == 1]


def golden_path(script: str, backend: str) -> Path:
    name = script.removeprefix("examples/").removesuffix(".yaml").replace("/", "-")
    return GOLDEN / f"{name}.{backend}.jsonl"


@pytest.mark.parametrize(("script", "backend"), CASES,
                         ids=[f"{s.removeprefix('examples/')}-{b}" for s, b in CASES])
def test_events_match_the_recorded_run(script, backend, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(ROOT)  # the start event names the script as given: keep it relative
    out = tmp_path / "run"
    assert main(["sim", script, "--backend", backend, "--out", str(out), "--no-plot",
                 "--quiet"]) == 0
    capsys.readouterr()
    got = (out / "events.jsonl").read_bytes()
    golden = golden_path(script, backend)
    if os.environ.get("NUDGE_REGOLD") == "1":
        golden.write_bytes(got)
    want = golden.read_bytes()
    if got != want:
        diff = difflib.unified_diff(want.decode().splitlines(), got.decode().splitlines(),
                                    "recorded", "now", lineterm="", n=0)
        pytest.fail(f"{script} on {backend}: events differ from {golden.name}\n"
                    + "\n".join(list(diff)[:40]))


def test_every_example_has_a_recording():
    """A new example gets its recording with NUDGE_REGOLD=1; a removed one loses it."""
    assert sorted(p.name for p in GOLDEN.glob("*.jsonl")) == sorted(
        golden_path(s, b).name for s, b in CASES)
