"""`nudge check --explain`, `--fix` and `--diff` as a user runs them."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

from nudge.cli import main
from nudge.dsl import CODES
from nudge.dsl.explain import DOC, pages

CASES = Path(__file__).parent / "cases"


def test_every_code_has_an_explanation_with_a_wrong_and_a_right_example():
    found = pages(DOC.read_text())
    assert set(found) == set(CODES), sorted(set(CODES) ^ set(found))
    for code, page in found.items():
        assert "Wrong:" in page and "Right:" in page, code
        assert page.count("```") >= 4, code
        assert CODES[code].split(":")[0] in page.splitlines()[0], code  # the meaning


def test_explain_prints_the_page_and_refuses_an_unknown_code(capsys):
    assert main(["check", "--explain", "e105"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("#### `E105`") and "right_shoulder(0.5 m, 1.5 m)" in out
    assert "#### `E106`" not in out
    assert main(["check", "--explain", "E999"]) == 2


def test_diff_shows_the_certain_fixes_and_writes_nothing(tmp_path, capsys):
    path = tmp_path / "u.nudge"
    shutil.copy(CASES / "unknown_unit_and_undefined_set.nudge", path)
    before = path.read_text()
    assert main(["check", "--diff", str(path)]) == 1
    out = capsys.readouterr().out
    assert "-    half_life: 15 sec\n+    half_life: 15 s\n" in out
    assert "+    rule push: when magnitude is firm then excite 0.3" in out
    assert path.read_text() == before


def test_fix_applies_only_certain_fixes_and_then_reports_what_is_left(tmp_path, capsys):
    out = ""
    for name in ("unknown_unit_and_undefined_set", "bare_number_on_an_angle",
                 "threshold_and_amount"):
        shutil.copy(CASES / f"{name}.nudge", tmp_path / f"{name}.nudge")
        main(["check", "--fix", str(tmp_path / f"{name}.nudge")])
        out += capsys.readouterr().out
    assert "15 s\n" in (tmp_path / "unknown_unit_and_undefined_set.nudge").read_text()
    assert "left_shoulder(10 deg, 30 deg)" in (tmp_path / "bare_number_on_an_angle.nudge"
                                               ).read_text()
    # `threshold: 25` may mean 0.25 or a slip of another kind: only a help, never rewritten
    assert "threshold: 25" in (tmp_path / "threshold_and_amount.nudge").read_text()
    assert re.search(r"E109 threshold must lie inside \(0, 1\), got 25", out)
    assert "E106" not in out and "E101" not in out


MIXED = """feature d "a distance" in [0 m, 1 m] {
    close = left_shoulder(5, 10 cm)
    far = right_shoulder(50 cm, 60 cm)
}
feature a "an angle" in [-180 deg, 180 deg] circular {
    x = triangle(-1, 0 rad, 1 rad)
    y = triangle(-30, 0 deg, 30 deg)
}
"""


def test_a_bare_number_gets_a_certain_unit_only_when_its_set_agrees(tmp_path, capsys):
    """`left_shoulder(5, 10 cm)` in a metre domain means 5 cm: adding the domain's `m` would
    change the rule, so --fix leaves it (with the set's own unit as the help); where the set
    writes the domain's unit, the fix is certain and applied."""
    path = tmp_path / "mixed.nudge"
    path.write_text(MIXED)
    assert main(["check", "--fix", str(path)]) == 1  # the uncertain ones remain errors
    fixed = path.read_text()
    assert "triangle(-30 deg, 0 deg, 30 deg)" in fixed
    assert "left_shoulder(5, 10 cm)" in fixed and "triangle(-1, 0 rad, 1 rad)" in fixed
    err = capsys.readouterr().out
    assert "write '5 cm'" in err and "write '-1 rad'" in err


def test_a_unit_typo_is_fixed_only_when_the_meaning_is_sure(tmp_path, capsys):
    folder = tmp_path / "rules"
    shutil.copytree(Path(__file__).resolve().parents[2] / "rules", folder)
    width = folder / "width.nudge"
    text = width.read_text()
    width.write_text(text.replace("step: 3 cm", "step: 3 cms")
                     .replace("half_life: 20 s", "half_life: 20 sekonds"))
    main(["check", "--fix", str(folder)])
    after = width.read_text()
    assert "step: 3 cm\n" in after  # a plural: sure
    assert "half_life: 20 sekonds" in after  # a near spelling (of what?): only a help line


def test_a_shipped_file_checked_alone_sees_its_folders_sensor_agents(capsys):
    """width.nudge reads `confusion`, which confusion.nudge beside it publishes: checking
    the one file must not call that feature unprovided (E126)."""
    rules = Path(__file__).resolve().parents[2] / "rules"
    for name in ("width.nudge", "height.nudge"):
        assert main(["check", str(rules / name)]) == 0, capsys.readouterr().out
