"""`nudge replay`: a recorded force/torque log through the network, as a run folder."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from nudge.cli import main
from nudge.runtime.plane import PlaneFrame

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def decisions(folder: Path) -> list[tuple]:
    """Shape and parameter changes: what, when (to 0.1 s) and, for a parameter, to the
    millimetre (a reflex's amount follows the push's force, which a 100 Hz log keeps to a
    few tenths of a newton)."""
    events = [json.loads(line) for line in (folder / "events.jsonl").open()]

    def mm(value):
        return round(value, 3) if isinstance(value, float) else value

    return [(e["kind"], mm(e.get("from")), mm(e.get("to")), e.get("name"), round(e["t"], 1))
            for e in events if e["kind"] in ("shape", "param")]


@pytest.mark.parametrize(("example", "backend"), [
    ("figure6", "kinematic"), ("width", "kinematic"), ("thickness", "kinematic"),
    ("pick", "kinematic"), ("ellipse", "kinematic"), ("figure6", "mujoco")])
def test_a_simulated_runs_trace_replays_to_the_same_decisions(tmp_path, example, backend):
    run, again = tmp_path / "run", tmp_path / "again"
    assert main(["sim", str(EXAMPLES / f"{example}.yaml"), "--backend", backend, "--out",
                 str(run), "--no-plot"]) == 0
    assert main(["replay", str(run / "trace.csv"), "--out", str(again), "--no-plot"]) == 0
    assert decisions(run) and decisions(again) == decisions(run)
    start = json.loads((again / "events.jsonl").open().readline())
    assert start["backend"] == "replay" and start["script"].endswith("trace.csv")


def test_a_world_frame_log_on_another_plane_replays_the_same(tmp_path):
    """The same run logged as a robot would log it: world coordinates, its path plane
    somewhere else and turned (here: 0.2 m to the left, tilted 30 degrees back)."""
    run = tmp_path / "run"
    assert main(["sim", str(EXAMPLES / "figure6.yaml"), "--backend", "kinematic", "--out",
                 str(run), "--no-plot"]) == 0
    tilt = np.radians(30.0)
    frame = PlaneFrame((0.3, -0.2, 0.9), (0.0, 1.0, 0.0), (np.sin(tilt), 0.0, np.cos(tilt)))
    rows = list(csv.DictReader((run / "trace.csv").open()))
    log = tmp_path / "robot_log.csv"
    with log.open("w", newline="") as out:
        writer = csv.writer(out)
        writer.writerow(["t", "px", "py", "pz", "fx", "fy", "fz", "temperature"])
        for row in rows:
            point = frame.point_to_world((float(row["x"]), float(row["z"])))
            force = frame.vector_to_world((float(row["fx"] or "nan"),
                                           float(row["fz"] or "nan")))
            writer.writerow([row["t"], *point, *("" if np.isnan(f) else f for f in force),
                             "21.5"])
    again = tmp_path / "again"
    args = ["replay", str(log), "--start", "triangle", "--param", "width=0.3",
            "--param", "height=0.2", "--out", str(again), "--no-plot",
            "--origin", "0.3", "-0.2", "0.9", "--x-axis", "0", "1", "0",
            "--z-axis", str(np.sin(tilt)), "0", str(np.cos(tilt))]
    assert main(args) == 0
    assert decisions(again) == decisions(run)


@pytest.mark.parametrize(("text", "message"), [
    ("t,x,z\n0,0,0\n", "no column fx, fz"),
    ("t,x,z,fx,fz\n0,0,0,1,1\n0.01,0,0,abc,1\n", ":3: column 'fx': 'abc' is not a number"),
    ("t,x,z,fx,fz\n0,0,0,1,1\n0.02,0,0,1,1\n0.01,0,0,1,1\n", ":4: t does not increase"),
    ("t,fx,fz\n0,1,1\n", "the header needs t, the position"),
    ("t,x,z,fx,fz\n0,0,0,1,1\n", "needs at least two samples"),
])
def test_a_bad_log_is_refused_naming_the_line_and_column(tmp_path, capsys, text, message):
    log = tmp_path / "log.csv"
    log.write_text(text)
    assert main(["replay", str(log), "--start", "rectangle"]) == 1
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_a_log_with_no_run_beside_it_needs_the_start(tmp_path, capsys):
    log = tmp_path / "log.csv"
    log.write_text("t,x,z,fx,fz\n0,0,0,0,0\n0.01,0,0,0,0\n")
    assert main(["replay", str(log)]) == 2
    assert "give --start SHAPE" in capsys.readouterr().err
    assert main(["replay", str(log), "--start", "rectangle", "--param", "width"]) == 1
    assert "write NAME=VALUE" in capsys.readouterr().err
