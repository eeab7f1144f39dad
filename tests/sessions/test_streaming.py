"""A run streams to disk as it goes: the same bytes as a run written at its end, memory that
does not grow with the run, and nothing lost when the run is cut short or killed."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from nudge.cli import main
from nudge.sessions.script import load_script
from nudge.sessions.session import run_script
from nudge.sim import kinematic

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
START = "start: {shape: rectangle, width: 0.3, height: 0.2}\n"


def strict_json(line: str) -> dict:
    def refuse(token: str):
        raise ValueError(f"not JSON: {token}")

    return json.loads(line, parse_constant=refuse)


def test_a_streamed_run_is_byte_identical_to_one_written_at_its_end(tmp_path):
    script = load_script(EXAMPLES / "figure6.yaml")
    kept = run_script(script, base=EXAMPLES, backend="kinematic")
    streamed = run_script(script, base=EXAMPLES, backend="kinematic", out=tmp_path / "run")
    assert streamed.trace.rows == [] and streamed.trace.count == len(kept.trace.rows)
    assert not (tmp_path / "run").exists()  # streamed beside it until put in place
    streamed.write(tmp_path / "run")
    assert (tmp_path / "run" / "events.jsonl").read_text() == kept.events.dumps()
    assert (tmp_path / "run" / "trace.csv").read_text() == kept.trace.dumps()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]  # no partial folder left


def test_a_rerun_replaces_the_files_and_keeps_others_beside_them(tmp_path):
    script = tmp_path / "short.yaml"
    script.write_text(START + "duration: 1\nbackend: kinematic\n")
    out = tmp_path / "run"
    assert main(["sim", str(script), "--out", str(out), "--no-plot"]) == 0
    (out / "notes.txt").write_text("mine")
    script.write_text(START + "duration: 2\nbackend: kinematic\n")
    assert main(["sim", str(script), "--out", str(out), "--no-plot", "--force"]) == 0
    assert (out / "notes.txt").read_text() == "mine"
    end = strict_json((out / "events.jsonl").read_text().splitlines()[-1])
    assert end["t"] == 2.0


def test_a_killed_run_leaves_the_previous_run_whole_and_its_stream_beside_it(tmp_path):
    """SIGKILL cannot be caught: the run folder still holds the previous run, untouched, and
    the hidden partial folder holds what the killed run streamed, in whole lines."""
    script = tmp_path / "long.yaml"
    script.write_text(START + "duration: 1\nbackend: kinematic\n")
    out = tmp_path / "run"
    assert main(["sim", str(script), "--out", str(out), "--no-plot"]) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    script.write_text(START + "duration: 3600\nbackend: kinematic\n")
    child = subprocess.Popen([sys.executable, "-m", "nudge.cli", "sim", str(script), "--out",
                              str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                             start_new_session=True)
    time.sleep(4.0)  # simulating by now: a 3600 s run takes far longer
    os.killpg(child.pid, signal.SIGKILL)
    child.wait(timeout=30)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    [partial] = tmp_path.glob(".run.partial-*")
    events = [strict_json(line) for line in (partial / "events.jsonl").read_text().splitlines()]
    assert events[0]["kind"] == "start" and events[0]["script"] == str(script)
    trace = (partial / "trace.csv").read_text()
    rows = trace.splitlines()
    assert len(rows) > 100  # at least one flush: a simulated second
    assert trace.endswith("\n") and len({row.count(",") for row in rows}) == 1


def test_a_plant_fault_mid_run_keeps_what_was_simulated(tmp_path, monkeypatch, capsys):
    """A failure of the plant (here a fault injected into the kinematic backend at 1.5 s) ends
    the run with its reason; the folder holds everything up to the fault."""
    real_tick = kinematic.KinematicBackend.tick

    def failing_tick(self, t: float) -> None:
        if t >= 1.5:
            raise FloatingPointError("the plant diverged")
        real_tick(self, t)

    monkeypatch.setattr(kinematic.KinematicBackend, "tick", failing_tick)
    script = tmp_path / "s.yaml"
    script.write_text(START + "duration: 10\nbackend: kinematic\n")
    out = tmp_path / "run"
    assert main(["sim", str(script), "--out", str(out)]) == 3
    err = capsys.readouterr().err
    assert "the run stopped at 1.5 s" in err and "the plant diverged" in err
    assert "Traceback" not in err
    events = [strict_json(line) for line in (out / "events.jsonl").read_text().splitlines()]
    assert [e["kind"] for e in events[-2:]] == ["run_stopped", "end"]
    assert events[-1]["reason"] == "fault" and events[-1]["t"] == pytest.approx(1.5)
    last = (out / "trace.csv").read_text().splitlines()[-1]
    assert 1.4 < float(last.split(",")[0]) <= 1.5
