"""Loading and checking many files: the short cuts a large network's load takes (a file's
resolution from its folder's, a `use` target found once per folder, a test checked once per
words) must give what the long way gives, links, folders and visibility included."""

from __future__ import annotations

from pathlib import Path

from test_dsl_evaluator import HAND

from nudge.dsl import check_paths
from nudge.dsl.loader import Loaded, expand, load

FEATURES = """
feature x in [0, 2] {
    low  = left_shoulder(0.5, 1.5)
    high = right_shoulder(0.5, 1.5)
}
"""


def agent(name: str, rules: str) -> str:
    return (f"parameter agent {name} {{\n parameter: size\n step: 1 cm\n half_life: 5 s\n"
            f" threshold: 0.5\n otherwise: ignore\n{rules}\n}}\n")


def codes(result) -> list[tuple[str, str, int]]:
    return [(d.code, d.span.path.name, d.span.line) for d in result.diagnostics]


def test_a_file_resolves_to_what_path_resolve_gives_through_links(tmp_path):
    real = tmp_path / "real"
    real.mkdir()
    (real / "a.nudge").write_text("# a\n")
    (tmp_path / "linked").symlink_to(real)  # a folder that is a link
    (real / "b.nudge").symlink_to(real / "a.nudge")  # a file that is a link
    loaded = Loaded()
    for path in (tmp_path / "linked" / "a.nudge", real / "b.nudge", real / "a.nudge",
                 tmp_path / "linked" / ".." / "real" / "a.nudge", Path("relative.nudge")):
        assert loaded.resolve(path) == path.resolve(), path
        assert loaded.resolve(path) == path.resolve(), path  # and again, from the memo


def test_a_use_through_a_linked_folder_is_held_to_the_folder_it_really_reads(tmp_path):
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "secret.nudge").write_text(FEATURES)
    rules = tmp_path / "rules"
    rules.mkdir()
    (rules / "door").symlink_to(outside)
    (rules / "door.nudge").symlink_to(outside / "secret.nudge")
    (rules / "a.nudge").write_text('use "door/secret.nudge"\n')
    (rules / "b.nudge").write_text('use "door.nudge"\n')
    result = check_paths([rules / "a.nudge", rules / "b.nudge"])
    assert [c for c, *_ in codes(result)] == ["E124", "E124"], codes(result)


def test_files_come_in_path_order_with_a_subfolder_between_them(tmp_path):
    for name in ("z.nudge", "a.nudge", "m/b.nudge", "m/a.nudge", "b/c/d.nudge", "m.nudge",
                 "notes.txt"):
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text("# empty\n")
    found = expand([tmp_path])
    assert found == sorted(found)
    assert [p.relative_to(tmp_path).as_posix() for p in found] == [
        "a.nudge", "b/c/d.nudge", "m/a.nudge", "m/b.nudge", "m.nudge", "z.nudge"]


def test_the_same_use_in_two_folders_names_each_folders_own_file(tmp_path):
    for folder, feature in (("one", "x"), ("two", "y")):
        (tmp_path / folder).mkdir()
        (tmp_path / folder / "common.nudge").write_text(
            FEATURES.replace("feature x", f"feature {feature}")
            + "parameter size in [1 cm, 50 cm]\n" * (folder == "one"))
    (tmp_path / "one" / "a.nudge").write_text(
        'use "common.nudge"\n' + agent("p", " rule r: when x is low then excite 1"))
    (tmp_path / "two" / "b.nudge").write_text(
        'use "common.nudge"\nuse "../one/common.nudge"\n'
        + agent("q", " rule r: when y is high then excite 1"))
    loaded = load([tmp_path])
    assert sorted(len(targets) for targets in loaded.uses.values()) == [0, 0, 1, 2]
    assert check_paths([tmp_path]).errors == []  # each finds its own feature


def test_a_test_clean_in_one_file_is_still_refused_where_its_feature_is_not_seen(tmp_path):
    (tmp_path / "features.nudge").write_text(HAND)
    rules = " rule r: when x is low then excite 1\n rule s: when x is very low then excite 1"
    (tmp_path / "a.nudge").write_text('use "features.nudge"\n'
                                      + agent("p", rules.replace("low", "mid")))
    (tmp_path / "b.nudge").write_text(agent("q", rules.replace("low", "mid")))
    (tmp_path / "c.nudge").write_text('use "features.nudge"\n'
                                      + agent("r", rules.replace("low", "mid")))
    result = check_paths([tmp_path])
    # b sees neither x nor size: each of its tests is said, as in a file checked alone
    alone = check_paths([tmp_path / "b.nudge", tmp_path / "features.nudge"])
    assert [c for c in codes(result) if c[1] == "b.nudge"] == codes(alone)
    assert [c for c, name, _ in codes(result) if name == "b.nudge"].count("E101") == 3


def test_a_test_in_error_is_said_wherever_it_stands(tmp_path):
    (tmp_path / "features.nudge").write_text(HAND)
    rules = "\n".join(f" rule r{i}: when x is against then excite 1" for i in range(3))
    (tmp_path / "a.nudge").write_text('use "features.nudge"\n' + agent("p", rules))
    (tmp_path / "b.nudge").write_text('use "features.nudge"\n' + agent("q", rules))
    result = check_paths([tmp_path])
    hedges = [(name, line) for c, name, line in codes(result) if c == "E103"]
    assert len(hedges) == 6 and len(set(hedges)) == 6, codes(result)


def test_a_use_through_dot_dot_past_no_folder_is_not_found_whatever_was_loaded(tmp_path):
    """`nowhere/..` resolves as text to the folder itself, but the system cannot go through
    a folder that is missing (or a file): such a `use` names no file, even when the file it
    would resolve to was loaded before."""
    (tmp_path / "common.nudge").write_text(FEATURES)
    (tmp_path / "a.nudge").write_text('use "common.nudge"\n')
    (tmp_path / "b.nudge").write_text('use "nowhere/../common.nudge"\n')
    (tmp_path / "c.nudge").write_text('use "a.nudge/../common.nudge"\n')
    together = [c for c in codes(check_paths([tmp_path])) if c[0].startswith("E")]
    alone = [c for c in codes(check_paths([tmp_path / "b.nudge", tmp_path / "c.nudge"]))
             if c[0].startswith("E")]
    assert together == alone == [("E112", "b.nudge", 1), ("E112", "c.nudge", 1)]


def test_a_link_reached_through_dot_dot_is_still_held_to_where_it_leads(tmp_path):
    """A link named after `nowhere/..` is resolved as `Path.resolve` does, so a `use` of it
    is refused as outside the folders, on disk and in an editor's buffer alike."""
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "secret.nudge").write_text(FEATURES)
    rules = tmp_path / "rules"
    rules.mkdir()
    (rules / "door.nudge").symlink_to(outside / "secret.nudge")
    (rules / "a.nudge").write_text('use "nowhere/../door.nudge"\n')
    loaded = Loaded()
    assert loaded.resolve(rules / "nowhere" / ".." / "door.nudge") == (
        rules / "nowhere" / ".." / "door.nudge").resolve()
    for overlay in (None, {rules / "door.nudge": FEATURES}):
        result = check_paths([rules / "a.nudge"], overlay=overlay)
        assert [c for c, *_ in codes(result)] == ["E124"], (overlay, codes(result))
