"""`nudge check` as a user meets it: output format, JSON, exit codes, and no tracebacks."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from nudge.cli import main
from nudge.rules import rules_dir

FIXTURES = Path(__file__).parent / "fixtures"


def test_shipped_rules_are_clean_even_when_strict(capsys):
    assert main(["check", "--strict", str(rules_dir())]) == 0
    out, err = capsys.readouterr()
    assert out == ""
    assert "0 errors, 0 warnings" in err


def test_text_diagnostic_shows_the_line_and_a_caret(capsys):
    assert main(["check", str(FIXTURES / "E104_order.nudge")]) == 1
    out = capsys.readouterr().out.splitlines()
    assert out[0].endswith("E104_order.nudge:2:25: E104 set 'mid' of 'f': values out of order; "
                           "triangle needs a <= b <= c with a < c: 0 at a, 1 at b, 0 at c")
    assert out[1] == "   2 |     mid = triangle(0.5, 0.2, 0.9)"
    assert out[2] == "     |                         ^~~"


def test_json_format_has_the_documented_fields(capsys):
    assert main(["check", "--format", "json", str(FIXTURES / "E109_threshold.nudge")]) == 1
    # (the fixtures' made-up feature `spot` is also E126: nothing in the runtime provides it)
    [entry] = [e for e in json.loads(capsys.readouterr().out) if e["code"] == "E109"]
    assert entry["code"] == "E109"
    assert entry["location"] == {"row": 4, "column": 16}
    assert entry["end_location"] == {"row": 4, "column": 17}
    assert entry["severity"] == "error"
    assert entry["filename"].endswith("E109_threshold.nudge")
    assert "threshold" in entry["message"]


def test_warnings_pass_unless_strict(capsys, tmp_path):
    # the W203 fixture's set, on a feature the runtime provides (else E126)
    text = (FIXTURES / "W203_unused_set.nudge").read_text().replace("feature f ", "feature "
                                                                     "duration ")
    (tmp_path / "w203.nudge").write_text(text.replace("when f is", "when duration is")
                                         .replace("or f is", "or duration is"))
    path = str(tmp_path / "w203.nudge")
    assert main(["check", path]) == 0
    assert main(["check", "--strict", path]) == 1


def test_usage_and_io_problems_exit_2(capsys, tmp_path):
    assert main(["check"]) == 2
    assert main(["check", str(tmp_path / "missing.nudge")]) == 2
    assert main(["check", "--format", "yaml", "x"]) == 2
    assert main([]) == 2


def test_undecodable_bytes_are_reported_not_raised(capsys, tmp_path):
    path = tmp_path / "binary.nudge"
    path.write_bytes(b"feature x in [0, 1]\n\xff\xfe\x00garbage")
    assert main(["check", str(path)]) == 1
    assert ":1:1: E002 not UTF-8 text" in capsys.readouterr().out


def test_console_script_runs_without_traceback(tmp_path):
    bad = tmp_path / "bad.nudge"
    bad.write_text("shape agent {{{{ when")
    run = subprocess.run([sys.executable, "-m", "nudge.cli", "check", str(bad)],
                         capture_output=True, text=True, check=False)
    assert run.returncode == 1
    assert "Traceback" not in run.stderr + run.stdout
    assert "bad.nudge:1:13: E001 expected a name" in run.stdout


def test_one_agent_file_is_checked_without_the_noise_of_its_shared_definitions(capsys):
    # features.nudge defines sets the cross agent never reads: not the cross file's business
    assert main(["check", "--strict", str(rules_dir() / "cross.nudge")]) == 0
    assert "0 errors, 0 warnings" in capsys.readouterr().err


def test_what_is_not_a_regular_rule_file_is_refused_not_read(capsys, tmp_path):
    """A pipe would block the checker for ever, a link loop has no file, a huge file would
    take minutes and gigabytes: each is E003, and the check goes on with the rest."""
    import os
    import shutil

    folder = tmp_path / "rules"
    shutil.copytree(rules_dir(), folder)
    os.mkfifo(folder / "pipe.nudge")
    (folder / "loop.nudge").symlink_to("loop.nudge")
    (folder / "sub").mkdir()
    (folder / "sub" / "up").symlink_to("..")  # a folder loop: the walk must not follow it
    (folder / "huge.nudge").write_text("# " + "x" * 1_100_000 + "\n")
    assert main(["check", str(folder)]) == 1
    out = capsys.readouterr().out
    for name, why in (("pipe.nudge", "not a regular file"), ("loop.nudge", "a symbolic link loop"),
                      ("huge.nudge", "too large to check")):
        assert f"{name}:1:1: E003 {why}" in out, out
    assert out.count("E003") == 3 and "E1" not in out  # the shipped files still check clean


def test_an_empty_folder_is_an_error(capsys, tmp_path):
    (tmp_path / "empty").mkdir()
    assert main(["check", str(tmp_path / "empty")]) == 1
    assert "E125 no rule files (*.nudge) here" in capsys.readouterr().out


def test_use_cannot_read_files_outside_the_checked_folders(capsys, tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("password=hunter2\n")
    folder = tmp_path / "mine"
    folder.mkdir()
    (folder / "a.nudge").write_text(f'use "{secret}"\nuse "../secret.txt"\n')
    assert main(["check", str(folder)]) == 1
    out = capsys.readouterr().out
    assert out.count("E124") == 2 and "hunter2" not in out
    assert main(["check", str(tmp_path)]) == 1  # checking the parent lets it in: E001 then
    assert "E124" not in capsys.readouterr().out


def test_json_format_is_json_on_every_exit(capsys, tmp_path):
    for args in (["check", "--format", "json"],
                 ["check", "--format", "json", str(tmp_path / "missing")]):
        assert main(args) == 2
        payload = json.loads(capsys.readouterr().out)
        assert payload[0]["severity"] == "error" and payload[0]["message"]


def test_a_long_source_line_is_shown_as_a_window(capsys, tmp_path):
    (tmp_path / "a.nudge").write_text("use " + '"' + "x" * 5000 + '.nudge"\n')
    assert main(["check", str(tmp_path / "a.nudge")]) == 1
    out = capsys.readouterr().out
    assert "E112" in out and max(len(line) for line in out.splitlines()) < 400
