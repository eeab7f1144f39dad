"""The examples in docs/language.md are checked against the real implementation.

- Every fenced block marked ```nudge is written to a temporary file next to copies of the
  shipped rules/features.nudge, families.nudge and parameters.nudge (so that it can `use`
  them) and checked with `nudge.dsl.check_paths`. It must check with no errors, unless its
  first line is a comment `# error: CODE`, in which case that code must be reported.
- A block (```nudge or ```yaml) whose first line is a comment naming a file in a folder,
  `# myshapes/hexagon.nudge`, is a file of the tutorial's own rules folder. The folder is
  built as the tutorial says: a copy of every shipped `*.nudge` file, plus those blocks
  written out verbatim. It must check with no errors (and the tutorial's files with no
  warnings either). The page's `$ nudge sim ... --rules ...` commands are run with
  `nudge.cli.main`: the tutorial's own (kinematic backend) must exit 0, print what the page
  shows, draw figure.png and record a `shape` event to the family the tutorial declares; a
  shipped example run with the tutorial's folder must print what the page shows, and the
  same as with the shipped rules.
- The ```pycon blocks are run as doctests in a temporary folder holding a copy of the shipped
  rules as `rules/` and the tutorial's folder, which is what the tutorial's "from the folder
  that holds myshapes/" means. The blocks of one section (`## ...`) are one session: later
  blocks see the names earlier ones defined.
- The reference tables name every diagnostic code, unit, membership shape, agent setting,
  family setting, function, geometric primitive and relation of `X against previous` that
  the implementation has, so that the page cannot silently fall behind the code.
"""

from __future__ import annotations

import doctest
import json
import re
import shlex
import shutil
from pathlib import Path

import pytest

from nudge.cli import main
from nudge.dsl import CODES, check_paths
from nudge.dsl.check_agents import SETTINGS
from nudge.dsl.check_families import FAMILY_SETTINGS
from nudge.dsl.expressions import FUNCTIONS, PRIMITIVES, RELATIONS
from nudge.dsl.fuzzy import SHAPES
from nudge.dsl.units import UNIT_SYMBOLS
from nudge.rules import rules_dir

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "language.md"
FENCE = re.compile(r"^```(\w*)\s*$")
EXPECT = re.compile(r"^#\s*error:\s*([EW]\d{3})\s*$")
FILE_MARK = re.compile(r"^#\s*([\w-]+/[\w.-]+\.(?:nudge|yaml))\s*$")
FAMILY = re.compile(r"^family\s+(\w+)", re.MULTILINE)
SHARED = ("features.nudge", "families.nudge", "parameters.nudge")
# how the page writes each geometric primitive (F a family, S one of its segments, X a feature)
PRIMITIVE_FORMS = {
    "distance_corner": "distance to corner of F", "distance_segment": "distance to segment F.S",
    "distance_path": "distance to F", "angle_segment": "angle to segment F.S",
    "angle_normal": "angle from normal of F", "length_nearest": "length of nearest segment of F",
    "nearest_corner": "nearest corner of F", "nearest_segment": "nearest segment of F",
    "against_previous": "X against previous", "previous_value": "previous X",
}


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


def tutorial_files() -> dict[str, str]:
    """The blocks that are files of the tutorial's folder, by path ('myshapes/x.nudge')."""
    out = {}
    for language in ("nudge", "yaml"):
        for _, text in blocks(language):
            match = FILE_MARK.match(first_line(text))
            if match:
                out[match.group(1)] = text
    return out


def tutorial_folder_name() -> str:
    folders = {path.split("/")[0] for path in tutorial_files()}
    assert len(folders) == 1, f"the tutorial's files should be in one folder, got {folders}"
    return folders.pop()


def tutorial_copy(root: Path) -> Path:
    """The tutorial's folder under `root`, made as the tutorial says: every shipped rule file
    copied in, then the page's files written next to them."""
    target = root / tutorial_folder_name()
    target.mkdir()
    for rule_file in sorted(rules_dir().glob("*.nudge")) + sorted(rules_dir().glob("*.yaml")):
        shutil.copy(rule_file, target / rule_file.name)  # the rules, and the gesture files
    for path, text in tutorial_files().items():
        (root / path).write_text(text, encoding="utf-8")
    return target


MARKED = re.compile(r"^#\s*([\w-]+/[\w.-]+\.nudge), the lines marked for tuning\s*$")
TUNE = re.compile(r" tune \[[^\]]*\]")


def mark_for_tuning(root: Path) -> list[str]:
    """Apply the tutorial's `# FOLDER/FILE.nudge, the lines marked for tuning` block: each
    line with a `tune [...]` replaces the one line of the file that reads the same without
    it. Returns the marked lines."""
    [(_, text)] = [(n, t) for n, t in blocks("text") if MARKED.match(first_line(t))]
    path = root / MARKED.match(first_line(text)).group(1)
    lines = path.read_text(encoding="utf-8").splitlines()
    marked = [line for line in text.splitlines()[1:] if TUNE.search(line)]
    for line in marked:
        plain = TUNE.sub("", line)
        hits = [i for i, old in enumerate(lines) if old == plain]
        assert len(hits) == 1, f"{plain!r} should be one line of {path.name}, found {hits}"
        lines[hits[0]] = line
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return marked


def shown_command(word: str) -> list[str]:
    """The arguments after `nudge` of the page's one `$ nudge WORD ... myshapes ...` line."""
    found = [shlex.split(line[2:])[1:] for _, text in blocks("text")
             for line in text.splitlines()
             if line.startswith(f"$ nudge {word} ") and tutorial_folder_name() in line]
    assert len(found) == 1, f"the tutorial should show one `$ nudge {word} ...`, got {found}"
    return found[0]


def test_the_tutorial_tunes_its_marked_numbers(tmp_path, monkeypatch, capsys):
    """Step 7: the marked file checks clean, its tunable numbers are the marked ones, and the
    page's `nudge tune` runs (a tiny study here: two trials, one performance a gesture)."""
    folder = tutorial_copy(tmp_path)
    marked = mark_for_tuning(tmp_path)
    result = check_paths([folder])
    assert not result.errors, render(result)
    assert len(result.program.tunables) == sum(len(TUNE.findall(line)) for line in marked)
    monkeypatch.chdir(tmp_path)
    args = shown_command("tune")
    assert args[1] == folder.name and "--out" in args
    tiny = {"--trials": "2", "--per-gesture": "1", "--per-focus": "2", "--laps": "0",
            "--test-trials": "0"}
    for flag, value in tiny.items():
        if flag in args:
            args[args.index(flag) + 1] = value
        else:
            args += [flag, value]
    run_as_shown(args, capsys)
    out = tmp_path / args[args.index("--out") + 1]
    tuned = check_paths([out / "rules"])
    assert not tuned.errors, render(tuned)
    assert {t.label for t in tuned.program.tunables} == \
        {t.label for t in result.program.tunables}


def test_the_tutorial_benchmarks_its_gesture(tmp_path, monkeypatch, capsys):
    folder = tutorial_copy(tmp_path)
    monkeypatch.chdir(tmp_path)
    args = shown_command("bench")
    assert "--rules" in args and args[args.index("--rules") + 1] == folder.name
    args = args[:]
    for flag, value in {"--trials": "1", "--laps": "0"}.items():
        args[args.index(flag) + 1] = value
    printed = run_as_shown(args, capsys)
    assert any(line.startswith("rectangle -> hexagon") for line in printed), printed


def tutorial_family() -> str:
    """The family the tutorial's rule file declares."""
    names = [name for path, text in tutorial_files().items() if path.endswith(".nudge")
             for name in FAMILY.findall(text)]
    assert len(names) == 1, f"the tutorial should declare one family, got {names}"
    return names[0]


def shown_runs() -> list[tuple[list[str], list[str]]]:
    """Each `$ nudge sim ... --rules ...` of the page's text blocks: the arguments after
    `nudge`, and the output lines shown under it (up to the next `$` line)."""
    runs = []
    for _, text in blocks("text"):
        lines = text.splitlines()
        for i, line in enumerate(lines):
            if line.startswith("$ nudge sim ") and "--rules" in line:
                shown = []
                for after in lines[i + 1:]:
                    if after.startswith("$"):
                        break
                    shown.append(after.rstrip())
                runs.append((shlex.split(line[2:])[1:], shown))
    return runs


def render(result) -> str:
    return "\n".join(d.render(result.sources.get(d.span.path)) for d in result.diagnostics)


NUDGE_BLOCKS = blocks("nudge")
SESSIONS = sessions()


def test_the_page_has_examples():
    assert len(NUDGE_BLOCKS) >= 20
    assert SESSIONS
    files = tutorial_files()
    assert any(p.endswith(".nudge") for p in files) and any(p.endswith(".yaml") for p in files), (
        "the tutorial's rule file and script should be marked '# FOLDER/NAME.nudge' and "
        f"'# FOLDER/NAME.yaml', got {sorted(files)}")
    assert shown_runs(), "the tutorial should show its `$ nudge sim ... --rules ...`"


@pytest.mark.parametrize(("line", "text"), NUDGE_BLOCKS,
                         ids=[f"line{line}" for line, _ in NUDGE_BLOCKS])
def test_nudge_block_checks_as_documented(tmp_path, line, text):
    for shared in SHARED:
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


def test_the_tutorial_folder_checks_clean(tmp_path):
    folder = tutorial_copy(tmp_path)
    result = check_paths([folder])
    assert not result.errors, render(result)
    own = {(tmp_path / p).resolve() for p in tutorial_files() if p.endswith(".nudge")}
    mine = [d for d in result.diagnostics if d.span.path.resolve() in own]
    assert mine == [], "\n".join(d.render(result.sources.get(d.span.path)) for d in mine)
    for path in own:  # `nudge check --strict myshapes/hexagon.nudge`, as the page shows
        alone = check_paths([path])
        assert alone.diagnostics == [], render(alone)


def run_as_shown(args: list[str], capsys) -> list[str]:
    """Run `nudge ARGS` and return its output lines; it must exit 0."""
    code = main(args)
    out, err = capsys.readouterr()
    assert code == 0, err
    return [line.rstrip() for line in out.splitlines()]


def assert_shows(shown: list[str], printed: list[str]) -> None:
    missing = [line for line in shown if line and line not in printed]
    assert not missing, f"the page shows {missing}, the run printed:\n" + "\n".join(printed)


def test_the_tutorial_run_switches_to_the_new_family(tmp_path, monkeypatch, capsys):
    folder = tutorial_copy(tmp_path).name
    monkeypatch.chdir(tmp_path)
    [(args, shown)] = [run for run in shown_runs() if run[0][1].startswith(folder + "/")]
    assert args[0] == "sim" and "--backend" in args and "--out" in args, args
    assert args[args.index("--backend") + 1] == "kinematic", "the tutorial's run should be fast"
    assert args[args.index("--rules") + 1] == folder
    assert_shows(shown, run_as_shown(args, capsys))
    out = tmp_path / args[args.index("--out") + 1]
    assert (out / "figure.png").is_file()
    events = [json.loads(line) for line in
              (out / "events.jsonl").read_text(encoding="utf-8").splitlines()]
    family = tutorial_family()
    assert family in events[0]["families"] and family in events[0]["family_colors"]
    assert [e["to"] for e in events if e["kind"] == "shape"] == [family]


def test_the_new_agent_leaves_the_shipped_examples_alone(tmp_path, monkeypatch, capsys):
    """The page's runs of shipped examples with the tutorial's folder print what it shows,
    and what they print with the shipped rules."""
    folder = tutorial_copy(tmp_path).name
    monkeypatch.chdir(tmp_path)
    others = [run for run in shown_runs() if not run[0][1].startswith(folder + "/")]
    assert others, "the tutorial should show a shipped example run with its folder"
    for args, shown in others:
        args = [str(ROOT / arg) if arg.startswith("examples/") else arg for arg in args]
        with_folder = run_as_shown(args, capsys)
        assert_shows(shown, with_folder)
        at = args.index("--rules")
        assert with_folder == run_as_shown(args[:at] + args[at + 2:], capsys)


@pytest.mark.parametrize(("title", "session"), SESSIONS, ids=[title for title, _ in SESSIONS])
def test_python_examples_run_as_shown(tmp_path, monkeypatch, title, session):
    shutil.copytree(rules_dir(), tmp_path / "rules",
                    ignore=shutil.ignore_patterns("*.py", "__pycache__"))
    tutorial_copy(tmp_path)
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
    ("family setting", list(FAMILY_SETTINGS)),
    ("function", list(FUNCTIONS)),
    ("relation of 'X against previous'", list(RELATIONS)),
    ("geometric primitive", [PRIMITIVE_FORMS.get(p, p) for p in PRIMITIVES]),
])
def test_reference_tables_cover_the_implementation(what, names):
    missing = [name for name in names if name not in table_rows()]
    assert not missing, f"docs/language.md has no table row for the {what}(s) {missing}"


def test_every_membership_shape_is_documented():
    text = DOC.read_text(encoding="utf-8")
    missing = [shape for shape in SHAPES if f"| `{shape}(" not in text]
    assert not missing, missing
