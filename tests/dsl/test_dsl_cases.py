"""The rule author's mistakes of issue 13, each with the exact `nudge check` output it gets.

Each `tests/dsl/cases/NAME.nudge` (or folder `NAME/`) is checked by the real CLI, from the
repository's root so that paths read as a user sees them; the text output must equal
`NAME.expected`, and the JSON output must carry the same help, notes and fixes. Every
expected output contains a `help:` line: the fix. To rewrite the files after a deliberate
change of wording: `NUDGE_UPDATE_CASES=1 pytest tests/dsl/test_dsl_cases.py`.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from nudge.cli import main

ROOT = Path(__file__).resolve().parents[2]
CASES = Path(__file__).parent / "cases"


def _cases() -> list[Path]:
    return sorted(p for p in CASES.iterdir() if p.suffix == ".nudge" or p.is_dir())


@pytest.fixture(autouse=True)
def _at_root(monkeypatch):
    monkeypatch.chdir(ROOT)


@pytest.mark.parametrize("case", _cases(), ids=lambda p: p.stem)
def test_case_output_is_the_expected_one_with_its_fix(case, capsys):
    target = str(case.relative_to(ROOT))
    assert main(["check", target]) in (0, 1)  # 0 for a warning alone
    out = capsys.readouterr().out
    expected = case.with_suffix(".expected") if case.is_file() else case.parent / (
        case.name + ".expected")
    if os.environ.get("NUDGE_UPDATE_CASES"):
        expected.write_text(out)
    assert out == expected.read_text()
    assert "= help: " in out


@pytest.mark.parametrize("case", _cases(), ids=lambda p: p.stem)
def test_json_carries_help_notes_and_fixes(case, capsys):
    assert main(["check", "--format", "json", str(case.relative_to(ROOT))]) in (0, 1)
    entries = json.loads(capsys.readouterr().out)
    assert entries and all(entry["help"] for entry in entries)
    for entry in entries:
        for note in entry["notes"]:
            assert set(note) == {"message", "filename", "location", "end_location"}
        if entry["fix"] is not None:
            assert entry["fix"]["applicability"] in ("safe", "unsafe")
            assert all("content" in edit and "location" in edit
                       for edit in entry["fix"]["edits"])


def test_one_mistake_gives_one_error_even_across_files(capsys):
    """A set outside its domain is the one error: no 'belongs to side_kind' elsewhere."""
    main(["check", str((CASES / "set_outside_domain").relative_to(ROOT))])
    out = capsys.readouterr().out
    assert out.count(": E") == 1 and "E105" in out and "belongs to" not in out


def test_an_unknown_unit_hides_no_other_error(capsys):
    main(["check", str((CASES / "unknown_unit_and_undefined_set.nudge").relative_to(ROOT))])
    out = capsys.readouterr().out
    assert "E106 unknown unit 'sec'; did you mean 's'?" in out
    assert "E101 undefined set 'frim'" in out
