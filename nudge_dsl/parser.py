"""Text to syntax tree, and syntax errors in words.

A file's tree is kept between runs (`parse_cache`); only a text never seen before is parsed,
by the lark grammar (`lark_syntax`, imported then and not before: a run whose files are all
kept never imports lark). A syntax error becomes a `RuleSyntaxError` carrying one `E001`
diagnostic whose message says what was expected in words ("expected a unit or ','"), never
lark's bare terminal names, and never a traceback.
"""

from __future__ import annotations

import re
from functools import lru_cache
from pathlib import Path

from . import ast, parse_cache
from .diagnostics import Diagnostic, RuleSyntaxError, point_span


@lru_cache(maxsize=256)
def parse_text(text: str, path: Path, keep: bool = True) -> ast.RuleFile:
    """Parse one file's text; raises `RuleSyntaxError` with a positioned diagnostic.

    Cached by text and path (the tree is immutable): checking one edited file re-reads the
    unchanged files it uses for free. Between runs, trees are kept by text (`parse_cache`);
    `keep=False` for a text that is not a file's (an editor's unsaved buffer, a text with a
    unit blanked out), which would only fill the cache: a kept tree may still serve it."""
    kept = parse_cache.load(text, path)
    if kept is not None:
        return kept
    from .lark_syntax import parse_items  # lark only for a text not kept

    try:
        items = parse_items(text, path)
    except RecursionError:  # hundreds of nested parentheses or a long chain of `not`
        line, column = _deepest(text)
        raise RuleSyntaxError([Diagnostic(
            "E004", "nested too deeply to check: write the condition with fewer levels of "
            "parentheses or 'not'", point_span(path, line, column))]) from None
    tree = ast.RuleFile(path=path, text=text, items=tuple(items))
    if keep:
        parse_cache.store(tree)
    return tree


def _deepest(text: str) -> tuple[int, int]:
    """(line, column), 1-based, of what nests deepest: the innermost parenthesis or the
    start of the longest chain of `not` (comments left out); (1, 1) if neither."""
    best, where = 0, (1, 1)
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0]
        for chain in re.finditer(r"(?:\bnot\s+){2,}", line):
            length = len(chain.group().split())
            if length > best:
                best, where = length, (number, chain.start() + 1)
    depth = 0
    for number, raw in enumerate(text.splitlines(), start=1):
        for column, char in enumerate(raw.split("#", 1)[0], start=1):
            if char == "(":
                depth += 1
                if depth > best:
                    best, where = depth, (number, column)
            elif char == ")":
                depth -= 1
    return where


MAX_RECOVERIES = 50  # unknown units read past in one file, at most


def parse_recovering(text: str, path: Path, *, keep: bool = True
                     ) -> tuple[ast.RuleFile | None, list[Diagnostic], set[tuple[int, int]]]:
    """Parse, reading past unknown units: each is reported (E106) and blanked out, so that
    the rest of the file is still parsed and checked (one mistake, one error, and every
    other error of the file too). Returns the file (None after any other syntax error),
    the diagnostics, and the (line, column) of every unknown unit. `keep`: the file's tree
    may be kept between runs (not for an editor's buffer; never for a blanked text)."""
    problems: list[Diagnostic] = []
    unknown: set[tuple[int, int]] = set()
    current = text
    for _ in range(MAX_RECOVERIES):
        try:
            parsed = parse_text(current, path, keep and current is text)
        except RuleSyntaxError as error:
            problems.extend(error.diagnostics)
            first = error.diagnostics[0]
            if first.code != "E106" or first.span.line != first.span.end_line:
                return None, problems, unknown
            current = _blank(current, first.span)
            unknown.add((first.span.line, first.span.column))
            continue
        return (parsed if current is text else ast.RuleFile(path, text, parsed.items),
                problems, unknown)
    return None, problems, unknown


def _blank(text: str, span: ast.Span) -> str:
    """The text with one line's span replaced by as many spaces (positions unchanged)."""
    lines = text.split("\n")
    row = lines[span.line - 1]
    lines[span.line - 1] = (row[:span.column - 1] + " " * (span.end_column - span.column)
                            + row[span.end_column - 1:])
    return "\n".join(lines)
