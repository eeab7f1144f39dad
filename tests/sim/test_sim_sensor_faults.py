"""Sensor faults injected from a script (`faults:`) on the real backends: each is logged with
its start and end, never read as a nudge, and the next real nudge is read as usual; no NaN or
infinity reaches the run folder; bad `faults:` entries are refused naming the field."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import pytest

from nudge.cli import main
from nudge.sessions.script import ScriptError, parse_script
from nudge.sessions.session import run_script

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
START = "start: {shape: rectangle}\n"
# A 0.6 s push up from 1 s (above the 1.5 N release level from about 1.02 s to 1.58 s), and
# a later, ordinary one at 3 s.
PUSHES = ("impulses:\n  - {at: 1.0, force: [0, 15], duration: 0.6}\n"
          "  - {at: 3.0, force: [0, 15], duration: 0.3}\n")
KINDS = ["nan", "inf", "stuck", "saturated", "dropout"]


def script(faults: str = "", *, backend: str = "kinematic", noise: float = 0.2,
           duration: float = 4.0, extra: str = ""):
    return parse_script(f"{START}duration: {duration}\nnoise: {noise}\nseed: 3\n"
                        f"backend: {backend}\n{PUSHES}{extra}"
                        + (f"faults:\n{faults}" if faults else ""))


def fault(kind: str, at: float = 1.1, duration: float = 0.3, axis: str | None = None) -> str:
    return (f"  - {{at: {at}, duration: {duration}, kind: {kind}"
            + (f", axis: {axis}" if axis else "") + "}\n")


def impulse_starts(result) -> list[float]:
    return [round(e["t_start"], 1) for e in result.events.of_kind("impulse")]


def faults_logged(result) -> list[dict]:
    return result.events.of_kind("sensor_fault")


def assert_one_fault(result, kind: str, *, start: float, end: float) -> None:
    """Logged once when it starts and once when it ends, the push under way discarded."""
    logged = faults_logged(result)
    assert [(e["fault"], e["state"]) for e in logged] == [(kind, "start"), (kind, "end")]
    began, ended = logged
    assert began["discarded"] is True and began["sensor"] == "wrench"
    assert start - 0.003 <= began["t_start"] <= start + 0.002  # a dropout: the last sample
    assert began["t_start"] <= began["t"] <= start + 0.025  # recognised within 25 ms
    assert ended["t"] == pytest.approx(end, abs=0.0025) and ended["reason"] == "recovered"
    assert ended["duration"] == pytest.approx(ended["t"] - began["t_start"], abs=1e-6)


def test_without_a_fault_both_pushes_are_nudges():
    """The rig of the tests below: the first push is read when the sensor tells the truth."""
    result = run_script(script())
    assert impulse_starts(result) == [1.0, 3.0]
    assert faults_logged(result) == []


@pytest.mark.parametrize(("kind", "axis"), [(k, None) for k in KINDS] + [
    ("nan", "x"), ("stuck", "z"), ("saturated", "x"), ("inf", "z")])
def test_a_fault_during_a_push_is_logged_and_no_nudge_and_the_next_push_is(kind, axis):
    result = run_script(script(fault(kind, axis=axis)))
    assert_one_fault(result, kind, start=1.1, end=1.4)
    assert impulse_starts(result) == [3.0]  # the rest of the first push is not a nudge either
    assert result.events.of_kind("lean") == []


def test_a_reading_stuck_during_a_push_is_not_one_long_impulse():
    """Frozen at the push's peak for 1.5 s: that reads as a push held 1.8 s, or a lean."""
    result = run_script(script(fault("stuck", at=1.3, duration=1.5)))
    assert_one_fault(result, "stuck", start=1.3, end=2.8)
    assert impulse_starts(result) == [3.0]
    assert result.events.of_kind("lean") == []


def test_a_fault_that_outlasts_the_run_ends_with_it():
    result = run_script(script(fault("nan", at=3.5, duration=10)))
    *_, ended = faults_logged(result)
    assert (ended["state"], ended["reason"], ended["t"]) == ("end", "run end", 4.0)
    assert result.events.events[-1]["kind"] == "end"


def test_a_trackball_can_fail_too():
    result = run_script(script(fault("nan"), extra="input: trackball\n"))
    logged = faults_logged(result)
    assert [(e["fault"], e["state"], e["sensor"]) for e in logged] == [
        ("nan", "start", "trackball"), ("nan", "end", "trackball")]
    assert impulse_starts(result) == [3.0]


def _strict(line: str) -> dict:
    def refuse(constant: str):
        raise ValueError(f"{constant} is not JSON")

    return json.loads(line, parse_constant=refuse)


def test_no_nan_or_infinity_reaches_the_run_folder(tmp_path, capsys):
    path = tmp_path / "faulty.yaml"
    path.write_text(START + "duration: 4\nnoise: 0.2\nbackend: kinematic\n" + PUSHES
                    + "faults:\n" + fault("inf", at=0.5) + fault("nan", axis="x")
                    + fault("inf", at=2.0, axis="z"))
    out = tmp_path / "run"
    assert main(["sim", str(path), "--out", str(out), "--no-plot"]) == 0
    assert "sensor fault: wrench inf" in capsys.readouterr().out
    events = [_strict(line) for line in (out / "events.jsonl").read_text().splitlines()]
    assert [e["fault"] for e in events if e["kind"] == "sensor_fault"] == ["inf"] * 2 \
        + ["nan"] * 2 + ["inf"] * 2
    with (out / "trace.csv").open(newline="") as f:
        rows = list(csv.DictReader(f))
    for row in rows:
        for name, cell in row.items():
            if name != "shape" and cell:
                assert math.isfinite(float(cell)), (row["t"], name, cell)
    def empty(column: str) -> set[float]:  # after the first row (no wrench written yet)
        return {round(float(r["t"]), 1) for r in rows[1:] if r[column] == ""}

    assert empty("fx") == {0.5, 0.6, 0.7, 0.8, 1.1, 1.2, 1.3, 1.4}  # inf, then x's NaN
    assert empty("fz") == {0.5, 0.6, 0.7, 0.8, 2.0, 2.1, 2.2, 2.3}  # inf, then z's inf


def test_the_same_script_and_seed_give_the_same_bytes(tmp_path):
    faults = fault("stuck", at=0.5) + fault("dropout") + fault("saturated", at=2.0, axis="x")
    first, second = run_script(script(faults)), run_script(script(faults))
    first.write(tmp_path / "a")
    second.write(tmp_path / "b")
    for name in ("events.jsonl", "trace.csv"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()
    assert len(faults_logged(first)) == 6


@pytest.mark.parametrize(("entry", "message"), [
    ("{at: 1, duration: 0.3, kind: smoke}",
     "faults.0.kind: Input should be 'nan', 'inf', 'stuck', 'saturated' or 'dropout'"),
    ("{at: .nan, duration: 0.3, kind: nan}", "faults.0.at: Input should be a finite number"),
    ("{at: true, duration: 0.3, kind: nan}", "faults.0.at: Input should be a valid number"),
    ("{at: -1, duration: 0.3, kind: nan}",
     "faults.0.at: Input should be greater than or equal to 0"),
    ("{at: 9, duration: 0.3, kind: nan}", "faults.0.at: 9 s is not before the run's end (4 s)"),
    ("{at: 1, duration: 0.001, kind: nan}",
     "faults.0.duration: Input should be greater than or equal to 0.01"),
    ("{at: 1, duration: .inf, kind: nan}",
     "faults.0.duration: Input should be a finite number"),
    ("{at: 1, kind: nan}", "faults.0.duration: Field required"),
    ("{at: 1, duration: 0.3, kind: nan, axis: y}", "faults.0.axis: Input should be 'x' or 'z'"),
    ("{at: 1, duration: 0.3, kind: dropout, axis: x}",
     "faults.0: 'axis' does not go with a dropout: the whole sample is lost"),
    ("{at: 1, duration: 0.3, kind: nan, colour: red}",
     "faults.0.colour: Extra inputs are not permitted"),
])
def test_a_bad_fault_is_refused_naming_its_field(entry, message):
    with pytest.raises(ScriptError) as caught:
        parse_script(f"{START}duration: 4\nfaults: [{entry}]\n")
    assert message in str(caught.value)


def test_a_stuck_fault_on_a_noiseless_sensor_is_warned_about(tmp_path, capsys):
    """Without noise a frozen reading cannot be told from a steady force: said, not hidden."""
    path = tmp_path / "quiet.yaml"
    path.write_text(START + "duration: 2\nbackend: kinematic\nfaults:\n" + fault("stuck"))
    assert main(["sim", str(path)]) == 0
    assert "warning: faults.0: a stuck reading is found only on a noisy sensor" \
        in capsys.readouterr().err


def test_the_example_runs_with_nudge_sim(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["sim", str(EXAMPLES / "sensor_fault.yaml"), "--backend", "kinematic",
                 "--out", str(out), "--no-plot"]) == 0
    events = [_strict(line) for line in (out / "events.jsonl").read_text().splitlines()]
    logged = [(e["fault"], e["state"]) for e in events if e["kind"] == "sensor_fault"]
    assert logged == [("nan", "start"), ("nan", "end"), ("dropout", "start"),
                      ("dropout", "end")]
    assert [e["t_start"] > 8 for e in events if e["kind"] == "impulse"] == [True]  # f2 only
    assert [(e["from"], e["to"]) for e in events if e["kind"] == "shape"] == [
        ("rectangle", "pick")]


@pytest.fixture(scope="module")
def arm_baseline():
    return run_script(script(backend="mujoco", duration=3.6))


@pytest.mark.parametrize("kind", ["nan", "stuck"])
def test_on_the_arm_the_push_still_moves_the_tool_while_the_sensor_lies(kind, arm_baseline):
    """MuJoCo: the fault is the sensor's, not the arm's. Until the push ends the tool moves
    exactly as with a truthful sensor (the servo's integral holds still on both), and
    only the truthful run reads the push as a nudge."""
    result = run_script(script(fault(kind), backend="mujoco", duration=3.6))
    assert_one_fault(result, kind, start=1.1, end=1.4)
    assert impulse_starts(result) == [3.0]
    assert impulse_starts(arm_baseline) == [1.0, 3.0]
    tool = [r[:3] for r in result.trace.rows if r[0] <= 1.6]  # t, x, z of the tool tip
    assert tool == [r[:3] for r in arm_baseline.trace.rows if r[0] <= 1.6]
    z = [r[2] for r in tool]
    assert max(z) - min(z[:100]) > 0.0005  # the push lifted the tool (by 0.8 mm)


def test_a_backend_that_cannot_inject_faults_refuses_them(monkeypatch):
    """A plant of one's own (a benchmark's, say) that ignores `faults:` must not run as if
    the sensor had failed and been fine."""
    from nudge.sessions import session
    from nudge.sim.kinematic import KinematicBackend

    monkeypatch.setitem(session.BACKENDS, "plain", lambda network, operator, script, seed:
                        KinematicBackend(network.board, operator))
    with pytest.raises(ScriptError, match="faults: the plain backend injects no sensor faults"):
        run_script(script(fault("nan")), backend="plain")
