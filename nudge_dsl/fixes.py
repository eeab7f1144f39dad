"""Applying the certain fixes of diagnostics to the text of their files.

A fix is a list of edits, each replacing a span (end exclusive) of one file. Edits are applied
from the end of a file backwards so that earlier positions stay valid; an edit that overlaps
one already taken is left for the next run, never merged.
"""

from __future__ import annotations

from pathlib import Path

from .ast import Span
from .diagnostics import Diagnostic, Edit


def _offset(lines: list[str], line: int, column: int) -> int:
    return sum(len(text) for text in lines[:line - 1]) + column - 1


def apply_edits(text: str, edits: list[Edit]) -> str:
    """The text with the edits made; overlapping edits after the first are dropped."""
    lines = text.splitlines(keepends=True)
    spans = []
    for edit in edits:
        spans.append((_offset(lines, edit.span.line, edit.span.column),
                      _offset(lines, edit.span.end_line, edit.span.end_column), edit.content))
    out, taken_from = text, len(text) + 1
    for start, end, content in sorted(spans, reverse=True):
        if end > taken_from:
            continue  # overlaps an edit already made
        out = out[:start] + content + out[end:]
        taken_from = start
    return out


def certain_fixes(diagnostics: list[Diagnostic]) -> dict[Path, list[Edit]]:
    """The edits of every safe fix, by file."""
    out: dict[Path, list[Edit]] = {}
    for diagnostic in diagnostics:
        if diagnostic.fix is not None and diagnostic.fix.safe:
            for edit in diagnostic.fix.edits:
                out.setdefault(edit.span.path, []).append(edit)
    return out


__all__ = ["Edit", "Span", "apply_edits", "certain_fixes"]
