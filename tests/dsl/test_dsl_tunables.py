"""Numbers marked `tune [low, high]`: the real grammar and checker find them, and a rewrite
changes their digits and nothing else."""

from __future__ import annotations

import difflib
import random
import shutil
from pathlib import Path

import pytest

from nudge.dsl import check_paths, load_program
from nudge.dsl import tunables as tn
from nudge.variants import variant_dir

AGENT = """\
use "features.nudge"
# a comment that must survive
shape agent probe "a probe" {
    votes_for: rectangle
    half_life: 30 s tune [10, 1 min]   # bare bound: seconds, like the number
    threshold: 0.25 tune [0.1, 0.5]
    floor: 0.45
    otherwise: ignore
    rule pull: when radial_angle is outward then excite 0.3 tune [0.05, 0.6] weight 0.8
}
"""


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    shutil.copytree(variant_dir("paper"), tmp_path / "rules",
                    ignore=shutil.ignore_patterns("*.md"))
    return tmp_path / "rules"


def test_marked_numbers_are_found_with_their_ranges_in_the_numbers_unit(folder):
    (folder / "probe.nudge").write_text(AGENT, encoding="utf-8")
    program = load_program([folder])
    probe = {t.label: t for t in program.tunables if t.label.startswith("probe.")}
    assert set(probe) == {"probe.half_life", "probe.threshold", "probe.pull.excite"}
    life = probe["probe.half_life"]
    assert (life.value, life.unit, life.low, life.high) == (30.0, "s", 10.0, 60.0)
    # the checked value is the number as written: the range changes nothing until tuned
    assert program.agents["probe"].half_life == 30.0
    assert program.agents["probe"].rules[0].amount == 0.3


def test_every_number_of_the_paper_rules_is_in_its_range():
    program = load_program([variant_dir("paper")])
    assert len(program.tunables) > 50
    assert len({t.label for t in program.tunables}) == len(program.tunables)
    for t in program.tunables:
        assert t.low <= t.value <= t.high, t.label


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_rewrite_changes_the_tuned_digits_and_nothing_else(folder, seed):
    program = load_program([folder])
    rng = random.Random(seed)
    chosen = rng.sample(program.tunables, k=len(program.tunables) // 2)
    values = {t.label: rng.uniform(t.low, t.high) for t in chosen}
    target = folder.parent / "tuned"
    changed = tn.write_tuned(program, values, folder, target)
    assert changed, "random values should move some numbers"

    tuned = load_program([target])
    by_label = {t.label: t for t in tuned.tunables}
    for t in program.tunables:
        expected = tn.quantize(t, values[t.label]) if t.label in values else t.value
        assert by_label[t.label].value == pytest.approx(expected, abs=1e-12), t.label
        assert (by_label[t.label].low, by_label[t.label].high) == (t.low, t.high)
    # line by line, a changed line differs only inside the numbers that were tuned
    spans: dict[str, list[tuple[int, int, int]]] = {}
    for t in tuned.tunables:
        if t.label in values:
            n = t.quantity.number
            spans.setdefault(Path(n.path).name, []).append((n.line, n.column, n.end_column))
    for path in sorted(folder.rglob("*")):
        if not path.is_file():
            continue
        before = path.read_text(encoding="utf-8").splitlines()
        after = (target / path.relative_to(folder)).read_text(encoding="utf-8").splitlines()
        assert len(before) == len(after)
        for number, (old, new) in enumerate(zip(before, after, strict=True), start=1):
            if old == new:
                continue
            digits = sorted((c, e) for line, c, e in spans.get(path.name, []) if line == number)
            assert digits, f"{path.name}:{number} changed but holds no tuned number"
            masked_new, masked_old = new, old
            for column, end in reversed(digits):
                masked_new = masked_new[:column - 1] + "#" + masked_new[end - 1:]
            # the old line with its numbers masked the same way, in its own columns
            old_digits = sorted((t.quantity.number.column, t.quantity.number.end_column)
                                for t in program.tunables if t.label in values
                                and Path(t.quantity.number.path).name == path.name
                                and t.quantity.number.line == number)
            for column, end in reversed(old_digits):
                masked_old = masked_old[:column - 1] + "#" + masked_old[end - 1:]
            assert masked_old == masked_new, "\n".join(difflib.unified_diff([old], [new]))


def test_values_are_written_to_the_digits_their_range_can_tell_apart(folder):
    (folder / "probe.nudge").write_text(AGENT, encoding="utf-8")
    program = load_program([folder])
    t = {t.label: t for t in program.tunables}
    assert tn.written(t["probe.pull.excite"], 0.123456) == "0.123"  # range 0.55 wide
    assert tn.written(t["probe.half_life"], 42.3456) == "42.3"  # range 50 s wide
    assert tn.written(t["probe.pull.excite"], 0.3) == "0.3"
    assert tn.written(t["probe.pull.excite"], 5.0) == "0.6"  # clipped to the range
    text = tn.rewrite(program, {"probe.half_life": 42.3456})
    (path, new), = text.items()
    assert "half_life: 42.3 s tune [10, 1 min]   # bare bound: seconds, like the number" in new
    assert "# a comment that must survive" in new


def test_an_unknown_label_is_refused(folder):
    program = load_program([folder])
    with pytest.raises(KeyError, match="not a tunable number"):
        tn.rewrite(program, {"nobody.half_life": 3.0})


def test_a_step_range_that_would_flip_the_step_is_refused(folder):
    width = (folder / "width.nudge").read_text(encoding="utf-8")
    (folder / "width.nudge").write_text(
        width.replace("step: 3 cm", "step: 3 cm tune [-1 cm, 5 cm]"), encoding="utf-8")
    result = check_paths([folder])
    assert [d.code for d in result.errors] == ["E122"]
    assert "width.step" in result.errors[0].message


def test_a_reflex_change_and_its_scale_can_be_tuned(folder):
    width = (folder / "width.nudge").read_text(encoding="utf-8")
    marked = width.replace("change width by 2 cm per 10 N of magnitude,",
                           "change width by 2 cm tune [1 cm, 4 cm] per 10 N tune [5, 20] of "
                           "magnitude,", 1)
    marked = marked.replace("at most 5 cm", "at most 5 cm tune [3 cm, 8 cm]", 1)
    assert marked != width
    (folder / "width.nudge").write_text(marked, encoding="utf-8")
    program = load_program([folder])
    found = {t.label: (t.low, t.high, t.unit) for t in program.tunables
             if t.label.startswith("width.stretch.")}
    assert found == {"width.stretch.by": (1.0, 4.0, "cm"), "width.stretch.per": (5.0, 20.0, "N"),
                     "width.stretch.at_most": (3.0, 8.0, "cm")}


def test_a_circular_set_may_not_be_tuned_out_of_its_domain(folder):
    features = (folder / "features.nudge").read_text(encoding="utf-8")
    marked = features.replace("against      = triangle(120 deg, 180 deg, 240 deg)",
                              "against      = triangle(120 deg, 180 deg tune [170, 200], "
                              "240 deg)", 1)
    assert marked != features
    (folder / "features.nudge").write_text(marked, encoding="utf-8")
    result = check_paths([folder])
    assert [d.code for d in result.errors] == ["E122"]
    assert "circular domain" in result.errors[0].message
