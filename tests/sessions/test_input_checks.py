"""Bad input refused up front: every number in a script real and finite, things timed past
the run's end, keys given twice; an output folder checked before anything is simulated,
and a run never left mixed with an older one's files."""

from __future__ import annotations

import pytest

from nudge.cli import main
from nudge.sessions.script import ScriptError, parse_script

START = "start: {shape: rectangle}\n"


@pytest.mark.parametrize(("text", "message"), [
    (START + "duration: .inf\n", "duration: Input should be a finite number, got inf"),
    (START + "duration: 5\nperiod: .nan\n", "period: Input should be a finite number"),
    (START + "duration: true\n", "duration: Input should be a valid number, got True"),
    (START + "duration: '5'\n", "duration: Input should be a valid number, got '5'"),
    (START + "duration: 5\nnoise: .inf\n", "noise: Input should be a finite number"),
    (START + "duration: 5\nseed: -1\n", "seed: Input should be greater than or equal to 0"),
    (START + "duration: 5\nseed: 1.5\n", "seed: Input should be a valid integer"),
    ("start: {shape: rectangle, width: .inf}\nduration: 5\n", "positive, finite number"),
    (START + "duration: 5\nimpulses: [{at: 1, force: [.nan, 15]}]\n",
     "impulses.0.force.0: Input should be a finite number"),
    (START + "duration: 5\nimpulses: [{near: [.nan, 0], force: [1, 2]}]\n",
     "impulses.0.near.0: Input should be a finite number"),
    (START + "duration: 5\nimpulses: [{near: [0, 0], within: .inf, force: [1, 2]}]\n",
     "impulses.0.within: Input should be a finite number"),
    (START + "duration: 5\nimpulses: [{at: .inf, force: [1, 2]}]\n",
     "impulses.0.at: Input should be a finite number"),
    (START + "duration: 5\nimpulses: [{at: 1, force: [1, 2], duration: true}]\n",
     "impulses.0.duration: Input should be a valid number"),
    (START + "duration: 5\nimpulses: [{at: 1, force: [1, 2], duration: 1e-9}]\n",
     "impulses.0.duration: Input should be greater than or equal to 0.001"),
    (START + "duration: 5\nimpulses: [{at: 7, force: [1, 2]}]\n",
     "impulses.0.at: 7 s is not before the run's end (5 s)"),
    (START + "duration: 5\nimpulses: [{near: [0, 0], after: 5, force: [1, 2]}]\n",
     "impulses.0.after: 5 s is not before the run's end (5 s)"),
    (START + "duration: 5\ndirectives: [{at: 9, remove: width}]\n",
     "directives.0.at: 9 s is not before the run's end (5 s)"),
    (START + "duration: 5\nduration: 6\n", "'duration' is given twice (first on line 2)"),
])
def test_a_bad_number_or_time_is_refused_naming_its_field(text, message):
    with pytest.raises(ScriptError) as caught:
        parse_script(text)
    assert message in str(caught.value)


def test_numbers_are_read_as_people_write_them():
    """1e-3 is a number (YAML 1.1 alone would read it as the string '1e-3')."""
    script = parse_script(START + "duration: 5\nimpulses: [{at: 1, force: [1e1, -2E0], "
                          "duration: 2e-1}]\n")
    assert script.impulses[0].force == (10.0, -2.0)
    assert script.impulses[0].duration == 0.2


def test_a_negative_seed_on_the_command_line_is_a_usage_error(tmp_path, capsys):
    script = tmp_path / "s.yaml"
    script.write_text(START + "duration: 1\n")
    assert main(["sim", str(script), "--seed", "-1"]) == 2
    assert "argument --seed: -1 is not between 0 and 2**63 - 1" in capsys.readouterr().err


def sim(tmp_path, out, *extra, script_name="s.yaml"):
    script = tmp_path / script_name
    script.write_text(START + "duration: 1\nbackend: kinematic\n")
    return main(["sim", str(script), "--out", str(out), *extra])


@pytest.mark.parametrize("where", ["a file", "under a file"])
def test_an_output_that_cannot_be_a_folder_is_refused_before_the_run(tmp_path, capsys,
                                                                      where):
    (tmp_path / "taken").write_text("not a folder")
    out = tmp_path / "taken" if where == "a file" else tmp_path / "taken" / "run"
    assert sim(tmp_path, out, "--no-plot") == 2
    captured = capsys.readouterr()
    assert "file" in captured.err and str(out) in captured.err
    assert "impulses detected" not in captured.out  # refused before simulating


def test_a_folder_of_other_files_or_another_scripts_run_is_kept(tmp_path, capsys):
    notes = tmp_path / "notes"
    notes.mkdir()
    (notes / "todo.txt").write_text("mine")
    assert sim(tmp_path, notes, "--no-plot") == 2
    assert "holds files that are not a run's (todo.txt)" in capsys.readouterr().err
    out = tmp_path / "run"
    assert sim(tmp_path, out, "--no-plot", script_name="first.yaml") == 0
    assert sim(tmp_path, out, "--no-plot", script_name="second.yaml") == 2
    assert "holds a run of" in capsys.readouterr().err
    assert sim(tmp_path, out, "--no-plot", script_name="first.yaml") == 0  # the same one
    assert sim(tmp_path, out, "--no-plot", "--force", script_name="second.yaml") == 0
    assert '"script": "' + str(tmp_path / "second.yaml") in (out / "events.jsonl").read_text()


def test_a_run_without_a_figure_does_not_keep_an_older_ones(tmp_path, capsys):
    out = tmp_path / "run"
    assert sim(tmp_path, out) == 0
    assert (out / "figure.png").is_file()
    assert sim(tmp_path, out, "--no-plot") == 0
    assert not (out / "figure.png").exists()
    assert sorted(p.name for p in out.iterdir()) == ["events.jsonl", "trace.csv"]  # no temp


def test_the_operator_sums_every_impulse_under_way_however_many_wait():
    """Timed impulses join the operator's list only when their time comes: the force at
    every step is still the sum over all of them (`applied` walks the whole script)."""
    import numpy as np

    from nudge.sessions.operator import ScriptedOperator
    from nudge.sessions.script import Impulse

    rng = np.random.default_rng(4)
    impulses = tuple(Impulse(at=float(rng.uniform(0, 5)), force=(float(rng.normal()), 1.0),
                             duration=float(rng.uniform(0.001, 0.5)),
                             profile=str(rng.choice(["half_sine", "square", "ramp"])))
                     for _ in range(300))
    operator = ScriptedOperator(impulses)
    for t in np.arange(0.0, 6.0, 0.001):
        got = operator.force_xz(float(t), 0.0, 0.0, 0.0, 0.0)
        assert np.allclose(got, operator.applied(float(t)), atol=1e-12), t
    assert operator.waiting == []  # all over: nothing left to walk


def test_a_period_too_fast_for_the_path_is_slowed_and_said_so(tmp_path, capsys):
    import json

    script = tmp_path / "fast.yaml"
    script.write_text(START + "duration: 1\nperiod: 0.001\nbackend: kinematic\n")
    assert main(["sim", str(script), "--out", str(tmp_path / "run")]) == 0
    assert "warning: period 0.001 is adjusted to" in capsys.readouterr().err
    events = [json.loads(line) for line in (tmp_path / "run" / "events.jsonl").open()]
    adjusted = [e for e in events if e["kind"] == "adjusted"]
    assert len(adjusted) == 1 and adjusted[0]["asked"] == 0.001
    assert events[0]["period"] == adjusted[0]["used"] > 1.0  # the start says what was used
    assert (tmp_path / "run" / "figure.png").is_file()


@pytest.mark.parametrize(("signal_name", "code"), [("SIGINT", 130), ("SIGTERM", 143)])
def test_an_interrupted_run_keeps_what_it_simulated(tmp_path, signal_name, code):
    """Ctrl+C or SIGTERM in the middle of `nudge sim`: the run folder is written, well formed,
    with an end event that says why, and the exit code is 128 + the signal."""
    import json
    import os
    import signal
    import subprocess
    import sys
    import time

    script = tmp_path / "long.yaml"
    script.write_text(START + "duration: 3600\nbackend: kinematic\n")
    out = tmp_path / "run"
    child = subprocess.Popen([sys.executable, "-m", "nudge.cli", "sim", str(script), "--out",
                              str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, start_new_session=True)
    time.sleep(4.0)  # started and simulating (a 3600 s run takes far longer than this)
    os.killpg(child.pid, getattr(signal, signal_name))
    _, err = child.communicate(timeout=60)
    assert child.returncode == code, err
    assert "interrupted at" in err and "Traceback" not in err
    events = [json.loads(line) for line in (out / "events.jsonl").open()]
    assert events[0]["kind"] == "start"
    assert events[-1]["kind"] == "end" and events[-1]["reason"] == "interrupted"
    assert 0.0 < events[-1]["t"] < 3600.0
    rows = (out / "trace.csv").read_text().splitlines()
    assert len(rows) > 100 and not any(p.name.startswith(".") for p in out.iterdir())
