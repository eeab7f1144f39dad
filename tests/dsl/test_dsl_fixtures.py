"""Every diagnostic code has a fixture file that must produce it at a marked line and column.

A fixture marks what it expects on the line after the offending one, in a comment whose caret
stands under the column: `#        ^ E104` (`#^ E112` marks column 1, which '#' covers).
The test reads the marks, runs the real checker on the file (or its folder, for multi-file
fixtures) and asserts that each marked code is reported exactly there, and that no unmarked
error appears.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from nudge.dsl import CODES, check_paths
from nudge.runtime.features import rule_inputs

FIXTURES = Path(__file__).parent / "fixtures"
MARK = re.compile(r"^(\s*#\s*)(\^)\s*([EW]\d{3})\s*$")


def marks(path: Path) -> list[tuple[str, int, int]]:
    """(code, line, column) of every mark in a fixture."""
    found = []
    lines = path.read_text().splitlines()
    for number, line in enumerate(lines, start=1):
        match = MARK.match(line)
        if match:
            column = len(match.group(1)) + 1 if match.group(1) != "#" else 1
            found.append((match.group(3), number - 1, column))
    return found


def fixture_cases():
    cases = []
    for path in sorted(FIXTURES.rglob("*.nudge")):
        for code, line, column in marks(path):
            target = path.parent if path.parent != FIXTURES else path
            cases.append(pytest.param(path, target, code, line, column,
                                      id=f"{path.relative_to(FIXTURES)}:{code}"))
    return cases


@pytest.mark.parametrize(("path", "target", "code", "line", "column"), fixture_cases())
def test_fixture_reports_its_code_at_the_mark(path, target, code, line, column):
    # E126 needs to know what the runtime provides, as `nudge check` does
    result = check_paths([target], provided=rule_inputs() if code == "E126" else None)
    where = [(d.code, d.span.line, d.span.column) for d in result.diagnostics
             if d.span.path.resolve() == path.resolve()]
    assert (code, line, column) in where, result.diagnostics
    unexpected = [d for d in result.errors if (d.code, d.span.line, d.span.column)
                  not in {(c, ln, col) for p in [path] for c, ln, col in marks(p)}
                  and d.span.path.resolve() == path.resolve()]
    assert not unexpected, unexpected


def test_every_code_has_a_fixture():
    covered = {code for path in FIXTURES.rglob("*.nudge") for code, _, _ in marks(path)}
    covered.add("E002")  # undecodable bytes: made at test time in test_dsl_check_cli.py
    covered.add("E003")  # a pipe, a link loop, a huge file: made at test time, the same file
    covered.add("E125")  # an empty folder: made at test time, the same file
    assert covered >= set(CODES), sorted(set(CODES) - covered)


def test_base_fixture_is_clean():
    assert check_paths([FIXTURES / "base.nudge"]).diagnostics == []
