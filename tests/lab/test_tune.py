"""`nudge tune` end to end on a tiny study: real rules, real operators, real Optuna, on 1 worker,
2 workers and a local Ray; a study resumes to the same trials it would have run at once."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import optuna
import pytest
import yaml

from nudge.cli import main
from nudge.dsl import check_paths, load_program
from nudge.lab.tuning import STUDY_FILE, STUDY_NAME
from nudge.rules import rules_dir
from nudge.variants import variant_dir

GESTURES = ("rectangle -> triangle", "width up, push")
TINY = ["--per-gesture", "1", "--laps", "0", "--test-trials", "0"]  # (--laps: appended)


@pytest.fixture(scope="module")
def rules(tmp_path_factory) -> Path:
    """The paper's rules (their numbers marked) and two of the shipped gestures."""
    folder = tmp_path_factory.mktemp("tune") / "rules"
    shutil.copytree(variant_dir("paper"), folder, ignore=shutil.ignore_patterns("*.md"))
    shipped = yaml.safe_load((rules_dir() / "gestures.yaml").read_text(encoding="utf-8"))
    chosen = [g for g in shipped["gestures"] if g["name"] in GESTURES]
    assert len(chosen) == len(GESTURES)
    (folder / "gestures.yaml").write_text(yaml.safe_dump({"gestures": chosen}),
                                          encoding="utf-8")
    return folder


def tune(rules: Path, out: Path, *extra: str, trials: int = 3) -> int:
    return main(["tune", str(rules), "--out", str(out), "--trials", str(trials), *TINY,
                 *extra])


def trials_of(out: Path) -> list[tuple]:
    storage = optuna.storages.JournalStorage(
        optuna.storages.journal.JournalFileBackend(str(out / STUDY_FILE)))
    study = optuna.load_study(study_name=STUDY_NAME, storage=storage)
    # (a trial left running by an interrupted run keeps its number, failed: numbers may skip)
    return [(t.params, t.values, t.user_attrs.get("values"))
            for t in study.trials if t.state.name == "COMPLETE"]


def test_a_tiny_study_is_the_same_on_one_and_two_workers(rules, tmp_path, capsys):
    # with the disturbance protocols too, and the test split read once
    full = ["--laps", "25", "--test-trials", "1", "--test-laps", "25"]
    assert tune(rules, tmp_path / "one", "--workers", "1", *full) == 0
    assert tune(rules, tmp_path / "two", "--workers", "2", *full) == 0
    one, two = trials_of(tmp_path / "one"), trials_of(tmp_path / "two")
    assert len(one) == 3
    assert one == two
    # the first trial is the rules as written; the sampler moved the others
    program = load_program([rules])
    assert one[0][2] == {t.label: t.value for t in program.tunables}
    assert one[1][2] != one[0][2]
    for name in ("report.md", "report.json", "pareto.md", "pareto.png"):
        assert (tmp_path / "one" / name).stat().st_size > 0
    assert (tmp_path / "one" / "report.json").read_text() == \
        (tmp_path / "two" / "report.json").read_text()


def test_the_chosen_rules_differ_from_the_given_ones_only_in_tuned_numbers(rules, tmp_path):
    out = tmp_path / "run"
    assert tune(rules, out, "--workers", "1", "--weights", "failures=0,impulses=0,wrong=0,"
                "unintended=0") == 0
    report = json.loads((out / "report.json").read_text())
    # with every weight 0 the earliest trial wins: the chosen rules are the given ones
    assert report["chosen"] == 0
    for path in rules.rglob("*"):
        if path.is_file():
            assert (out / "rules" / path.relative_to(rules)).read_bytes() == path.read_bytes()
    # choose by impulses alone, and the tuned folder checks clean with the tuned values
    shutil.rmtree(out)
    assert tune(rules, out, "--workers", "1", "--weights", "failures=0,wrong=0,"
                "unintended=0") == 0
    report = json.loads((out / "report.json").read_text())
    tuned = check_paths([out / "rules"])
    assert not tuned.errors
    got = {t.label: t.value for t in tuned.program.tunables}
    assert got == report["values"]


def test_an_interrupted_study_resumes_to_the_same_trials(rules, tmp_path):
    assert tune(rules, tmp_path / "once", "--workers", "1") == 0
    resumed = tmp_path / "resumed"
    assert tune(rules, resumed, "--workers", "1", trials=2) == 0
    # a trial left running, as an interrupted run leaves it: marked failed, then redone
    storage = optuna.storages.JournalStorage(
        optuna.storages.journal.JournalFileBackend(str(resumed / STUDY_FILE)))
    optuna.load_study(study_name=STUDY_NAME, storage=storage).ask()
    assert tune(rules, resumed, "--workers", "1") == 0
    assert trials_of(resumed) == trials_of(tmp_path / "once")


def test_a_resume_with_other_settings_is_refused(rules, tmp_path, capsys):
    assert tune(rules, tmp_path / "a", "--workers", "1", trials=1) == 0
    capsys.readouterr()
    assert tune(rules, tmp_path / "a", "--workers", "1", "--seed", "7", trials=2) == 2
    assert "holds a study with other settings: --seed 0 (now 7)" in capsys.readouterr().err


@pytest.mark.parametrize(("make", "expected"), [
    (lambda p: p.write_text("x"), "is a file, not a folder"),
    (lambda p: (p.mkdir(), (p / "notes.txt").write_text("mine")), "holds other files"),
])
def test_a_bad_out_folder_is_refused_before_any_trial(rules, tmp_path, capsys, make,
                                                      expected):
    out = tmp_path / "out"
    make(out)
    assert tune(rules, out, "--workers", "1") == 2
    assert expected in capsys.readouterr().err


def test_out_inside_the_rules_is_refused(rules, capsys):
    assert tune(rules, rules / "tuned", "--workers", "1") == 2
    assert "inside the rules being tuned" in capsys.readouterr().err
    assert not (rules / "tuned").exists()


def test_rules_without_tunable_numbers_are_refused(tmp_path, capsys):
    assert main(["tune", str(rules_dir()), "--out", str(tmp_path / "o")]) == 2
    assert "no number" in capsys.readouterr().err


def test_a_tiny_study_is_the_same_on_a_local_ray(rules, tmp_path):
    import ray  # noqa: F401 - the 'ray' extra, which .ci/run installs: a failure, not a skip
    assert tune(rules, tmp_path / "serial", "--workers", "1", trials=2) == 0
    assert tune(rules, tmp_path / "ray", "--ray", "auto", "--workers", "2", trials=2) == 0
    assert trials_of(tmp_path / "ray") == trials_of(tmp_path / "serial")


def test_tuning_the_rules_a_study_wrote_into_its_own_folder_is_refused(rules, tmp_path,
                                                                        capsys):
    out = tmp_path / "run"
    shutil.copytree(rules, out / "rules")
    assert tune(out / "rules", out, "--workers", "1") == 2
    assert "holds the rules being tuned" in capsys.readouterr().err
    assert (out / "rules" / "width.nudge").is_file()


def test_ctrl_c_keeps_every_completed_trial_and_writes_the_report(rules, tmp_path):
    """Ctrl+C reaches the whole process group, the workers too: the study stops, exits 130,
    writes what the completed trials give, and prints no traceback."""
    out, err = tmp_path / "run", tmp_path / "stderr.txt"
    command = [sys.executable, "-m", "nudge.cli", "tune", str(rules), "--out", str(out),
               "--trials", "50", "--workers", "2", *TINY]
    with err.open("w") as stream:
        process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=stream,
                                   start_new_session=True)
        deadline = time.monotonic() + 120
        while "2/50 trials" not in err.read_text() and time.monotonic() < deadline:
            assert process.poll() is None, err.read_text()
            time.sleep(0.2)
        os.killpg(process.pid, signal.SIGINT)
        code = process.wait(timeout=60)
    text = err.read_text()
    assert code == 130, text
    assert "interrupted" in text and "Traceback" not in text
    done = trials_of(out)
    assert 2 <= len(done) < 50
    report = (out / "report.md").read_text()
    assert f"{len(done)} trials completed" in report and "was not read" in report


def test_a_ctrl_c_inside_optunas_journal_lock_is_an_interruption(tmp_path):
    """Optuna's lock, interrupted while released, raises FileNotFoundError for its rename
    file instead of KeyboardInterrupt: `nudge tune` takes that for the Ctrl+C it is, and
    clears the lock the stopped writer left, so that the report can still read the study."""
    from nudge.lab import tuning

    lost = FileNotFoundError(2, "No such file or directory",
                             str(tmp_path / "study.journal.lock1f2e.rename"))
    assert tuning.interrupted_in_lock(lost)
    assert not tuning.interrupted_in_lock(FileNotFoundError(2, "gone", str(tmp_path / "x")))
    lock = tmp_path / "study.journal.lock"
    lock.symlink_to(tmp_path / "study.journal")
    tuning.release_stale_lock(tmp_path)
    assert not lock.is_symlink()
    tuning.release_stale_lock(tmp_path)  # nothing left to clear: no error
