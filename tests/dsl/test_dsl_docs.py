"""The examples in docs/language.md are checked against the real implementation.

- Every fenced block marked ```nudge is written to a temporary file next to a copy of the
  shipped rules/features.nudge (so that it can `use "features.nudge"`) and checked with
  `nudge.dsl.check_paths`. It must check with no errors, unless its first line is a comment
  `# error: CODE`, in which case that code must be reported.
- A block whose first line is `# rules/NAME.nudge` is a file meant for the rules folder: it is
  also added to a copy of the shipped rules, and the whole folder must then check with no
  errors and no warnings (as `nudge check --strict rules/` would).
- The ```pycon blocks are run as doctests in a temporary folder holding that copy as `rules/`,
  which is what the tutorial's "from the repository root" means. The blocks of one section
  (`## ...`) are one session: later blocks see the names earlier ones defined.
- The reference tables name every diagnostic code, unit, membership shape and agent setting
  that the implementation has, so that the page cannot silently fall behind the code.
"""

from __future__ import annotations

import doctest
import re
import shutil
from pathlib import Path

import pytest

from nudge.dsl import CODES, check_paths
from nudge.dsl.check_agents import SETTINGS
from nudge.dsl.fuzzy import SHAPES
from nudge.dsl.units import UNIT_SYMBOLS
from nudge.rules import rules_dir

DOC = Path(__file__).resolve().parents[2] / "docs" / "language.md"
FENCE = re.compile(r"^```(\w*)\s*$")
EXPECT = re.compile(r"^#\s*error:\s*([EW]\d{3})\s*$")
RULES_FILE = re.compile(r"^#\s*rules/(\w+\.nudge)\s*$")


def blocks(language: str) -> list[tuple[int, str]]:
    """(line of the opening fence, text) of every fenced block of one language."""
    found, lines = [], DOC.read_text(encoding="utf-8").splitlines()
    i = 0
    while i < len(lines):
        match = FENCE.match(lines[i])
        if match and match.group(1):
            start, body = i + 1, []
            i += 1
            while i < len(lines) and not FENCE.match(lines[i]):
                body.append(lines[i])
                i += 1
            if match.group(1) == language:
                found.append((start, "\n".join(body) + "\n"))
        i += 1
    return found


def sessions() -> list[tuple[str, list[tuple[int, str]]]]:
    """The pycon blocks grouped by the top-level section (`## ...`) they stand in."""
    headings = [(number, line) for number, line in
                enumerate(DOC.read_text(encoding="utf-8").splitlines(), start=1)
                if line.startswith("## ")]
    groups: dict[str, list[tuple[int, str]]] = {}
    for line, text in blocks("pycon"):
        title = max((h for h in headings if h[0] < line), default=(0, "top"))[1]
        groups.setdefault(title.lstrip("# "), []).append((line, text))
    return list(groups.items())


def first_line(text: str) -> str:
    return text.splitlines()[0].strip() if text.strip() else ""


def rules_files() -> dict[str, str]:
    """The blocks that are meant to be files of the rules folder, by file name."""
    out = {}
    for _, text in blocks("nudge"):
        match = RULES_FILE.match(first_line(text))
        if match:
            out[match.group(1)] = text
    return out


def shipped_rules_copy(folder: Path) -> Path:
    """A copy of the shipped rule files, plus the page's rules-folder blocks."""
    target = folder / "rules"
    shutil.copytree(rules_dir(), target, ignore=shutil.ignore_patterns("*.py", "__pycache__"))
    for name, text in rules_files().items():
        (target / name).write_text(text, encoding="utf-8")
    return target


def render(result) -> str:
    return "\n".join(d.render(result.sources.get(d.span.path)) for d in result.diagnostics)


NUDGE_BLOCKS = blocks("nudge")
SESSIONS = sessions()


def test_the_page_has_examples():
    assert len(NUDGE_BLOCKS) >= 20
    assert SESSIONS
    assert rules_files(), "the tutorial's final file should be marked '# rules/NAME.nudge'"


@pytest.mark.parametrize(("line", "text"), NUDGE_BLOCKS,
                         ids=[f"line{line}" for line, _ in NUDGE_BLOCKS])
def test_nudge_block_checks_as_documented(tmp_path, line, text):
    for shared in ("features.nudge", "families.nudge", "parameters.nudge"):
        shutil.copy(rules_dir() / shared, tmp_path / shared)
    path = tmp_path / "example.nudge"
    path.write_text(text, encoding="utf-8")
    result = check_paths([path])
    expected = EXPECT.match(first_line(text))
    if expected:
        code = expected.group(1)
        assert code in {d.code for d in result.diagnostics}, (
            f"docs/language.md:{line}: the block should report {code}, got:\n{render(result)}")
    else:
        assert not result.errors, f"docs/language.md:{line}: unexpected errors:\n{render(result)}"


def test_rules_folder_blocks_keep_the_shipped_rules_clean(tmp_path):
    result = check_paths([shipped_rules_copy(tmp_path)])
    assert result.diagnostics == [], render(result)


@pytest.mark.parametrize(("title", "session"), SESSIONS, ids=[title for title, _ in SESSIONS])
def test_python_examples_run_as_shown(tmp_path, monkeypatch, title, session):
    shipped_rules_copy(tmp_path)
    monkeypatch.chdir(tmp_path)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    names: dict = {}
    report: list[str] = []
    for line, text in session:
        test = doctest.DocTestParser().get_doctest(text, names, f"language.md:{line}",
                                                   str(DOC), line)
        runner.run(test, out=report.append, clear_globs=False)
        names = test.globs
    assert runner.failures == 0, "".join(report)


def table_rows() -> set[str]:
    """The first cell of every table row of the page, without backticks."""
    rows = set()
    for row in DOC.read_text(encoding="utf-8").splitlines():
        if row.startswith("|"):
            rows.add(row.split("|")[1].strip().strip("`"))
    return rows


@pytest.mark.parametrize(("what", "names"), [
    ("diagnostic code", sorted(CODES)),
    ("unit", list(UNIT_SYMBOLS)),
    ("agent setting", list(SETTINGS)),
])
def test_reference_tables_cover_the_implementation(what, names):
    missing = [name for name in names if name not in table_rows()]
    assert not missing, f"docs/language.md has no table row for the {what}(s) {missing}"


def test_every_membership_shape_is_documented():
    text = DOC.read_text(encoding="utf-8")
    missing = [shape for shape in SHAPES if f"| `{shape}(" not in text]
    assert not missing, missing
