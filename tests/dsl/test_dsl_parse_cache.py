"""Syntax trees kept between runs (nudge_dsl/parse_cache.py): a kept tree is the tree the
grammar gives, under the path it is loaded for; anything wrong with the cache is a miss."""

from __future__ import annotations

import gc
import os
import pickle
import pickletools
import subprocess
import sys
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


def walk_nodes(node):
    """Every value in a tree, parents first: into tuples (spans, names and tuple nodes
    among them) and the fields of dataclass nodes."""
    yield node
    if isinstance(node, (tuple, list, frozenset)):
        for item in node:
            yield from walk_nodes(item)
    elif hasattr(node, "__dataclass_fields__"):
        for name in node.__dataclass_fields__:
            yield from walk_nodes(getattr(node, name))


def spans(node) -> list[ast.Span]:
    """Every span in a tree."""
    return [value for value in walk_nodes(node) if isinstance(value, ast.Span)]


def node_classes(node) -> list[type]:
    """The class of every value in a tree, parents first."""
    return [type(value) for value in walk_nodes(node)]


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

    def string(text: str) -> bytes:
        return b"\x8c" + bytes([len(text)]) + text.encode()

    # a global looked up attribute by attribute from the syntax module: a way to any
    # function reachable from it (protocol 4's STACK_GLOBAL, then a call)
    through_the_module = (b"\x80\x04" + string("nudge.dsl.ast")
                          + string("dataclasses.inspect.os.environ.setdefault") + b"\x93"
                          + string("NUDGE_TEST_UNPICKLED") + string("1") + b"\x86R.")
    for bad in (b"not a pickle", pickle.dumps(Foreign()), pickle.dumps(("a", "tuple")),
                through_the_module):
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


def test_every_shipped_tree_comes_back_node_for_node_with_its_classes(cache, monkeypatch):
    """Spans and names are tuples that the unpickler rebuilds in C; every other node is
    rebuilt by its constructor. Either way a kept tree is the grammar's tree, class for
    class, not merely equal to it."""
    for path in sorted(rules_dir().glob("*.nudge")):
        text = path.read_text()
        parse_text(text, path)
        parse_text.cache_clear()
        kept, fresh = parse_cache.load(text, path), fresh_parse(text, path, monkeypatch)
        assert kept == fresh
        assert node_classes(kept) == node_classes(fresh)
        assert [type(s) for s in spans(kept)] == [type(s) for s in spans(fresh)]
        assert {type(s) for s in spans(kept)} == {ast.Span}
        names = [item.name for item in kept.items if hasattr(item, "name")]
        assert names and {type(name) for name in names} == {ast.Name}
        assert [n.text for n in names] == [item.name.text for item in fresh.items
                                           if hasattr(item, "name")]


def test_a_span_or_name_is_made_by_name_not_by_position():
    """A span is a tuple: `Span(path, line, ...)` would be a mistake tuple() refuses, so
    that no five-argument call makes a span of the wrong length."""
    with pytest.raises(TypeError):
        ast.Span(Path("a.nudge"), 1, 2, 1, 5)
    span = ast.Span.at(Path("a.nudge"), 1, 2, 1, 5)
    assert (span.path, span.line, span.column, span.end_line, span.end_column) == (
        Path("a.nudge"), 1, 2, 1, 5)
    assert repr(span) == ("Span(path=PosixPath('a.nudge'), line=1, column=2, end_line=1, "
                          "end_column=5)")
    name = ast.Name.of("width", span)
    assert (name.text, name.span) == ("width", span)
    assert pickle.loads(pickle.dumps(name)) == name and type(pickle.loads(pickle.dumps(name))) \
        is ast.Name


def test_a_tuple_node_equals_only_its_own_class_and_takes_every_field():
    span = ast.Span.at(Path("a.nudge"), 1, 1, 1, 9)
    test = ast.Test.of(ast.Name.of("x", span), False, (), ast.Name.of("low", span), span)
    both, either = ast.And.of((test, test), span), ast.Or.of((test, test), span)
    assert both != either and not both == either and both != tuple(both)
    again = ast.And.of((test, test), span)
    assert both == again and hash(both) == hash(again) and not both != again
    assert len({both, either, again}) == 2
    with pytest.raises(TypeError, match="Quantity.of takes 5 fields"):
        ast.Quantity.of(1.0, "cm", span)
    amount = ast.Quantity.of(1.0, "cm", span, None, span)
    assert (amount.value, amount.unit, amount.tune, amount.number) == (1.0, "cm", None, span)
    assert repr(amount).startswith("Quantity(value=1.0, unit='cm', span=Span(")
    assert pickle.loads(pickle.dumps(either)) == either
    assert type(pickle.loads(pickle.dumps(either))) is ast.Or


def test_a_quantity_where_a_list_of_names_is_expected_is_an_error_not_a_list(tmp_path):
    """A quantity is a tuple node: a check that asks for a tuple of names must not take it
    for one."""
    (tmp_path / "f.nudge").write_text(
        'parameter size in [1 cm, 50 cm]\nfamily s "x" {\n    uses: 5 cm\n'
        "    corner a = (0 cm, 0 cm)\n    corner b = (5 cm, 0 cm)\n"
        "    corner c = (0 cm, 5 cm)\n}\n")
    result = check_paths([tmp_path])
    assert [(d.code, d.span.line) for d in result.errors] == [("E113", 3)]


def test_a_kept_agent_file_calls_no_constructor_but_its_few_dataclass_nodes():
    """What makes reading back a kept tree fast: its conditions, rules, quantities and
    confidences are rebuilt by the unpickler alone; only the other nodes (the agent, the
    file, a `use`) are constructor calls."""
    path = rules_dir() / "rectangle.nudge"
    tree = fresh_parse_plain(path)
    ops = [op.name for op, _, _ in pickletools.genops(
        pickle.dumps(tree, protocol=pickle.HIGHEST_PROTOCOL))]
    called = {id(node) for node in walk_nodes(tree) if hasattr(node, "__dataclass_fields__")}
    assert len(called) <= 3
    assert ops.count("REDUCE") == len(called) + 1  # and the file's path, once
    assert ops.count("NEWOBJ") > 300


def fresh_parse_plain(path: Path) -> ast.RuleFile:
    from nudge.dsl.lark_syntax import parse_items

    return ast.RuleFile(path, path.read_text(), tuple(parse_items(path.read_text(), path)))


def test_a_run_whose_trees_are_all_kept_never_imports_lark(cache):
    """The grammar is only for texts never seen: lark (and its regular-expression checks)
    is not imported by a later load of the same files."""
    probe = ("import sys\nfrom nudge.dsl import load_program\nfrom nudge.rules import "
             "rules_dir\nload_program([rules_dir()])\nprint('lark' in sys.modules)")
    env = {**os.environ, "NUDGE_CACHE_DIR": str(cache), "NUDGE_PARSE_CACHE": "1"}
    runs = [subprocess.run([sys.executable, "-c", probe], env=env, check=True,
                           capture_output=True, text=True).stdout.split()[-1]
            for _ in range(2)]
    assert runs == ["True", "False"]  # the first run parses and keeps; the second reads back


def test_a_tree_read_back_is_freed_by_reference_counting(cache, tmp_path):
    """No reference cycle holds a kept tree: once dropped it is gone at once, even where the
    collector never looks (a large load freezes what it built: gc_pause.py)."""
    path = tmp_path / "width.nudge"
    parse_text(TEXT, path)
    gc.collect()
    enabled = gc.isenabled()
    gc.disable()
    try:
        tree = parse_cache.load(TEXT, path)
        assert tree is not None
        del tree
        assert gc.collect() == 0
    finally:
        if enabled:
            gc.enable()
