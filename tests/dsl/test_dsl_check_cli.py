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
    [entry] = json.loads(capsys.readouterr().out)
    assert entry["code"] == "E109"
    assert entry["location"] == {"row": 4, "column": 16}
    assert entry["end_location"] == {"row": 4, "column": 17}
    assert entry["severity"] == "error"
    assert entry["filename"].endswith("E109_threshold.nudge")
    assert "threshold" in entry["message"]


def test_warnings_pass_unless_strict(capsys):
    path = str(FIXTURES / "W203_unused_set.nudge")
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
