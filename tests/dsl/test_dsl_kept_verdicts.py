"""The family checks' verdicts kept between runs (nudge_dsl/kept_verdicts.py): the same
diagnostics whether a family is drawn or its verdict read back, a miss whenever the family
or the parameters change, and a corrupt entry only a miss."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from nudge.dsl import check_families, check_paths, kept_verdicts

FIXTURES = Path(__file__).parent / "fixtures"


@pytest.fixture
def cache(tmp_path, monkeypatch) -> Path:
    folder = tmp_path / "cache"
    monkeypatch.setenv("NUDGE_CACHE_DIR", str(folder))
    monkeypatch.setenv("NUDGE_PARSE_CACHE", "1")
    monkeypatch.setattr(check_families, "_VERDICTS", {})  # as a new process: disk only
    return folder


def kept(folder: Path) -> list[Path]:
    return sorted((folder / kept_verdicts.FOLDER).rglob("*.json"))


def checked(folder: Path) -> list[tuple]:
    """The diagnostics of the bow tie fixture, as a new process sees them."""
    check_families._VERDICTS.clear()
    return [(d.code, d.message, tuple(d.span)) for d in check_paths([folder]).diagnostics]


def bow_tie(tmp_path: Path) -> Path:
    folder = tmp_path / "rules"
    folder.mkdir()
    for name in ("E119_bow_tie.nudge", "base.nudge"):
        shutil.copy(FIXTURES / name, folder / name)
    return folder


def test_a_kept_verdict_gives_the_diagnostics_of_drawing_the_family(cache, tmp_path,
                                                                     monkeypatch):
    folder = bow_tie(tmp_path)
    drawn = checked(folder)
    assert "E119" in [code for code, _, _ in drawn]
    assert len(kept(cache)) == 2  # the bow tie and base.nudge's own family
    draws = []
    original = check_families._draw_over_grid
    monkeypatch.setattr(check_families, "_draw_over_grid",
                        lambda *a: draws.append(1) or original(*a))
    assert checked(folder) == drawn  # read back: same codes, messages and carets
    assert draws == []


def test_a_changed_family_or_parameter_range_is_drawn_again(cache, tmp_path):
    folder = bow_tie(tmp_path)
    checked(folder)
    assert len(kept(cache)) == 2
    family = folder / "E119_bow_tie.nudge"
    family.write_text(family.read_text().replace(
        "corner s = (0 cm, size)", "corner s = (0 cm, size)\n    corner t = (0 cm, 1 cm)"))
    checked(folder)
    assert len(kept(cache)) == 3  # the bow tie again; base.nudge's family unchanged
    base = folder / "base.nudge"
    text = base.read_text()
    assert "parameter size in [10 cm, 40 cm]" in text
    base.write_text(text.replace("[10 cm, 40 cm]", "[10 cm, 30 cm]"))
    checked(folder)
    assert len(kept(cache)) == 5  # a parameter range is part of both families' keys


def test_a_corrupt_entry_is_a_miss_and_the_cache_off_keeps_nothing(cache, tmp_path,
                                                                     monkeypatch):
    folder = bow_tie(tmp_path)
    drawn = checked(folder)
    for entry in kept(cache):
        entry.write_text("[[\"E119\", 3]]")  # not what was kept: unusable
    assert checked(folder) == drawn
    for entry in kept(cache):
        entry.write_bytes(b"\x80 not json")
    assert checked(folder) == drawn
    shutil.rmtree(cache)
    monkeypatch.setenv("NUDGE_PARSE_CACHE", "0")
    assert checked(folder) == drawn
    assert not cache.exists() or kept(cache) == []


def test_a_copy_of_the_folder_shares_the_verdicts_under_its_own_path(cache, tmp_path):
    """A tuning study checks each trial's copy of the rules in a folder of its own."""
    folder = bow_tie(tmp_path)
    drawn = checked(folder)
    copy = tmp_path / "trial-7"
    shutil.copytree(folder, copy)
    again = checked(copy)
    assert len(kept(cache)) == 2
    assert [(c, m) for c, m, _ in again] == [(c, m) for c, m, _ in drawn]
    assert {where[0] for _, _, where in again} <= set(copy.iterdir())


def test_the_unit_a_range_is_written_in_is_part_of_the_verdict(cache, tmp_path):
    """Messages give values in the parameter's own unit: the same range in millimetres
    is another verdict, not the centimetres' one read back."""
    folder = bow_tie(tmp_path)
    assert any("size = 10 cm" in message for _, message, _ in checked(folder))
    base = folder / "base.nudge"
    base.write_text(base.read_text().replace("[10 cm, 40 cm]", "[100 mm, 400 mm]"))
    messages = [message for _, message, _ in checked(folder)]
    assert any("size = 100 mm" in message for message in messages), messages
    assert not any(" cm)" in message for message in messages)


def test_an_editors_unsaved_text_keeps_no_verdict(cache, tmp_path):
    folder = bow_tie(tmp_path)
    family = folder / "E119_bow_tie.nudge"
    edited = family.read_text().replace("corner s = (0 cm, size)", "corner s = (0 cm, size)\n"
                                        "    corner t = (0 cm, 1 cm)")
    check_families._VERDICTS.clear()
    result = check_paths([folder], overlay={family.resolve(): edited})
    assert "E119" in [d.code for d in result.diagnostics]
    assert kept(cache) == []
