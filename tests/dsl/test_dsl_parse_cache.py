"""Syntax trees kept between runs (nudge_dsl/parse_cache.py): a kept tree is the tree the
grammar gives, under the path it is loaded for; anything wrong with the cache is a miss."""

from __future__ import annotations

import os
import pickle
from pathlib import Path

import pytest
from test_dsl_evaluator import HAND, shape_agent

from nudge.dsl import ast, check_paths, parse_cache
from nudge.dsl.diagnostics import RuleSyntaxError
from nudge.dsl.parser import parse_text
from nudge.rules import rules_dir

TEXT = (rules_dir() / "width.nudge").read_text()


@pytest.fixture
def cache(tmp_path, monkeypatch) -> Path:
    folder = tmp_path / "cache"
    monkeypatch.setenv("NUDGE_CACHE_DIR", str(folder))
    monkeypatch.setenv("NUDGE_PARSE_CACHE", "1")
    parse_text.cache_clear()  # the in-process cache would answer before the disk's
    yield folder
    parse_text.cache_clear()


def entries(folder: Path) -> list[Path]:
    return sorted((folder / parse_cache.FOLDER).rglob("*.pickle"))


def fresh_parse(text: str, path: Path, monkeypatch) -> ast.RuleFile:
    monkeypatch.setenv("NUDGE_PARSE_CACHE", "0")
    parse_text.cache_clear()
    try:
        return parse_text(text, path)
    finally:
        monkeypatch.setenv("NUDGE_PARSE_CACHE", "1")
        parse_text.cache_clear()


def spans(node) -> list[ast.Span]:
    """Every span in a tree."""
    found = []

    def walk(value) -> None:
        if isinstance(value, ast.Span):
            found.append(value)
        elif isinstance(value, (tuple, list, frozenset)):
            for item in value:
                walk(item)
        elif hasattr(value, "__dataclass_fields__"):
            for name in value.__dataclass_fields__:
                walk(getattr(value, name))

    walk(node)
    return found


def test_a_kept_tree_is_the_grammars_tree_under_the_path_it_is_loaded_for(cache, tmp_path,
                                                                          monkeypatch):
    first, copy = tmp_path / "a" / "width.nudge", tmp_path / "b" / "other_name.nudge"
    parse_text(TEXT, first)
    assert len(entries(cache)) == 1
    assert parse_cache.load(TEXT, copy) is not None  # the copy's text is kept: a hit
    parse_text.cache_clear()
    kept = parse_text(TEXT, copy)
    assert kept == fresh_parse(TEXT, copy, monkeypatch)
    assert kept.path == copy and {span.path for span in spans(kept)} == {copy}
    assert len(spans(kept)) > 50
    assert len(entries(cache)) == 1  # copies of a text share one entry


def test_a_corrupt_or_foreign_entry_is_a_miss_and_is_replaced(cache, tmp_path, monkeypatch):
    path = tmp_path / "width.nudge"
    parse_text(TEXT, path)
    (entry,) = entries(cache)
    want = fresh_parse(TEXT, path, monkeypatch)

    class Foreign:  # an entry that would run code when unpickled
        def __reduce__(self):
            return (exec, ("import os; os.environ['NUDGE_TEST_UNPICKLED'] = '1'",))

    monkeypatch.delenv("NUDGE_TEST_UNPICKLED", raising=False)

    for bad in (b"not a pickle", pickle.dumps(Foreign()), pickle.dumps(("a", "tuple"))):
        entry.write_bytes(bad)
        assert parse_cache.load(TEXT, path) is None
        parse_text.cache_clear()
        assert parse_text(TEXT, path) == want
        assert parse_cache.load(TEXT, path) == want  # re-kept
    assert "NUDGE_TEST_UNPICKLED" not in os.environ  # nothing but syntax nodes is unpickled


def test_a_file_with_a_syntax_error_is_not_kept(cache, tmp_path):
    broken = TEXT.replace("half_life:", "half_life", 1)
    for _ in range(2):
        with pytest.raises(RuleSyntaxError):
            parse_text(broken, tmp_path / "broken.nudge")
        parse_text.cache_clear()
    assert entries(cache) == []


def test_the_cache_off_or_unwritable_changes_nothing_but_speed(tmp_path, monkeypatch):
    path = tmp_path / "width.nudge"
    monkeypatch.setenv("NUDGE_CACHE_DIR", str(tmp_path / "off"))
    want = fresh_parse(TEXT, path, monkeypatch)
    monkeypatch.setenv("NUDGE_PARSE_CACHE", "0")
    assert parse_text(TEXT, path) == want
    assert not (tmp_path / "off").exists()
    a_file = tmp_path / "a_file"
    a_file.write_text("")
    monkeypatch.setenv("NUDGE_CACHE_DIR", str(a_file))  # a folder cannot be made here
    monkeypatch.setenv("NUDGE_PARSE_CACHE", "1")
    parse_text.cache_clear()
    assert parse_text(TEXT, path) == want
    parse_text.cache_clear()


def test_a_change_to_the_grammar_or_the_tree_code_is_a_miss(cache, tmp_path, monkeypatch):
    path = tmp_path / "width.nudge"
    parse_text(TEXT, path)
    assert parse_cache.load(TEXT, path) is not None
    monkeypatch.setattr(parse_cache, "_code_digest", lambda: b"another grammar")
    assert parse_cache.load(TEXT, path) is None


def test_an_editors_buffer_and_a_blanked_unit_are_not_kept(cache, tmp_path):
    """The language server checks the unsaved text at every change: keeping each would fill
    the cache with texts no file has. A file with an unknown unit is parsed with the unit
    blanked out; that text is no file's either."""
    text = HAND + shape_agent(" rule up: when push is firm then excite 0.4")
    path = tmp_path / "hand.nudge"
    path.write_text(text)
    result = check_paths([path], overlay={path.resolve(): text.replace("0.4", "0.5")})
    assert result.errors == [] and entries(cache) == []
    typo = tmp_path / "typo.nudge"
    typo.write_text(text.replace("5 N, 15 N", "5 N, 15 Nx"))
    assert [d.code for d in check_paths([typo]).errors] == ["E106"]
    assert entries(cache) == []
    assert check_paths([path]).errors == []  # a file as it is on disk is kept
    assert len(entries(cache)) == 1
