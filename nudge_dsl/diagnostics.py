"""Diagnostics: what the checker says about a file, and the one error family of the package.

A diagnostic is data (code, severity, span, message) so that the CLI can print it as text with
a caret, like ruff or mypy, or as JSON for editors. Codes are stable: tests and users rely on
them, so a code is never reused for another meaning.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path

from .ast import Span


class Severity(StrEnum):
    ERROR = "error"
    WARNING = "warning"


# Every code the checker can emit, with a one-line meaning (shown by `nudge check --codes`).
CODES: dict[str, str] = {
    "E001": "syntax error",
    "E002": "file cannot be read or decoded",
    "E003": "not a regular file, or too large to check",
    "E004": "nested too deeply to check",
    "E101": "undefined name",
    "E102": "duplicate name",
    "E103": "set, hedge or value applied to the wrong feature",
    "E104": "membership parameters out of order",
    "E105": "membership parameter outside the feature's domain",
    "E106": "unit mismatch or unknown unit",
    "E107": "amount or weight outside [0, 1]",
    "E108": "half-life not positive",
    "E109": "threshold outside (0, 1), or reflex level outside (0, 1]",
    "E110": "floor outside [0, 1]",
    "E111": "include cycle",
    "E112": "missing include",
    "E113": "missing, unknown or misplaced setting",
    "E114": "bad domain, membership shape, step or scale",
    "E115": "action not allowed for this rule or agent",
    "E116": "a keyword used as a name that conditions or expressions could never refer to",
    "E117": "an expression or segment that cannot mean anything where it stands",
    "E118": "a family that cannot be drawn: too few vertices, a piece of no length, no area, "
            "an arc no ellipse draws, a value that cannot be computed, or a limit outside its "
            "parameter's range",
    "E119": "a family that crosses itself",
    "E120": "a closed family that runs clockwise",
    "E121": "a family that leaves the workspace",
    "E122": "a tune range that runs backwards, leaves out its own number, or reaches values "
            "the setting does not allow",
    "E123": "'tune' on a number that cannot be tuned",
    "E124": "'use' of a file outside the folders being checked",
    "E125": "no rule files to check: nothing would run",
    "E126": "a feature that a rule reads but nothing provides: it could only ever be missing",
    "W201": "part of a feature's domain is covered by no set",
    "W202": "rule can never fire",
    "W203": "unused set",
    "W204": "unused feature",
    "W205": "unused parameter",
}


WINDOW = 120  # characters of a source line shown under a diagnostic, at most


@dataclass(frozen=True, slots=True)
class Note:
    """A second location that explains the first: where a set or feature is defined."""

    message: str
    span: Span | None = None


@dataclass(frozen=True, slots=True)
class Edit:
    """Replace the text of `span` (end exclusive) with `content`."""

    span: Span
    content: str


@dataclass(frozen=True, slots=True)
class Fix:
    """Edits that repair a diagnostic. `safe` fixes are certain (`nudge check --fix` applies
    them); the others are a likely intent that the author should confirm."""

    message: str
    edits: tuple[Edit, ...]
    safe: bool = True


@dataclass(frozen=True, slots=True)
class Diagnostic:
    code: str
    message: str
    span: Span
    help: str | None = None  # the fix in words, rustc's `help:` line
    notes: tuple[Note, ...] = field(default=())
    fix: Fix | None = None

    @property
    def severity(self) -> Severity:
        return Severity.WARNING if self.code.startswith("W") else Severity.ERROR

    def sort_key(self) -> tuple:
        return (str(self.span.path), self.span.line, self.span.column, self.code)

    def render(self, source: str | None) -> str:
        """`path:line:col: CODE message`, then the source line and a caret under the span."""
        head = f"{self.span.path}:{self.span.line}:{self.span.column}: {self.code} {self.message}"
        if source is None:
            return "\n".join([head, *self._footer(5)])
        lines = source.splitlines()
        if not 1 <= self.span.line <= len(lines):
            return "\n".join([head, *self._footer(5)])
        text = lines[self.span.line - 1].expandtabs(1)
        start = max(self.span.column - 1, 0)
        if self.span.end_line == self.span.line and self.span.end_column > self.span.column:
            width = self.span.end_column - self.span.column
        else:
            width = max(len(text.rstrip()) - start, 1)
        if len(text) > WINDOW:  # a window of a long line around the span, not all of it
            left = max(0, min(start - WINDOW // 4, len(text) - WINDOW))
            shown = text[left:left + WINDOW]
            text = ("..." if left else "") + shown + ("..." if left + WINDOW < len(text) else "")
            start = start - left + (3 if left else 0)
            width = max(1, min(width, WINDOW - (start - (3 if left else 0))))
        gutter = f"{self.span.line:>4} | "
        caret = " " * (len(gutter) - 2) + "| " + " " * start + "^" + "~" * (width - 1)
        return "\n".join([head, f"{gutter}{text}", caret, *self._footer(len(gutter) - 2)])

    def _footer(self, indent: int) -> list[str]:
        """rustc's `= help:` and `= note:` lines under the caret."""
        pad = " " * indent
        out = [f"{pad}= help: {self.help}"] if self.help else []
        for note in self.notes:
            where = (f"{note.span.path}:{note.span.line}:{note.span.column}: "
                     if note.span is not None else "")
            out.append(f"{pad}= note: {where}{note.message}")
        return out

    def to_json(self) -> dict:
        return {
            "filename": str(self.span.path),
            "location": {"row": self.span.line, "column": self.span.column},
            "end_location": {"row": self.span.end_line, "column": self.span.end_column},
            "code": self.code,
            "message": self.message,
            "severity": self.severity.value,
            "help": self.help,
            "notes": [_note_json(note) for note in self.notes],
            "fix": _fix_json(self.fix),
        }


def _location(span: Span) -> dict:
    return {"filename": str(span.path), "location": {"row": span.line, "column": span.column},
            "end_location": {"row": span.end_line, "column": span.end_column}}


def _note_json(note: Note) -> dict:
    where = _location(note.span) if note.span is not None else {
        "filename": None, "location": None, "end_location": None}
    return {"message": note.message, **where}


def _fix_json(fix: Fix | None) -> dict | None:
    """ruff's shape: applicability, message and edits with exclusive end locations."""
    if fix is None:
        return None
    return {"applicability": "safe" if fix.safe else "unsafe", "message": fix.message,
            "edits": [{"content": e.content, **_location(e.span)} for e in fix.edits]}


class NudgeError(Exception):
    """The base of every error the package raises on purpose; carries its diagnostics."""

    def __init__(self, diagnostics: list[Diagnostic], sources: dict[Path, str] | None = None):
        self.diagnostics = diagnostics
        self.sources = sources or {}  # file text by path, to draw the carets
        first = diagnostics[0] if diagnostics else None
        summary = (
            f"{first.span.path}:{first.span.line}:{first.span.column}: {first.code} {first.message}"
            if first
            else "invalid rules"
        )
        super().__init__(summary)


class RuleSyntaxError(NudgeError, SyntaxError):
    """A file that does not parse."""


class RuleCheckError(NudgeError, ValueError):
    """Files that parse but fail a semantic check."""


def point_span(path: Path, line: int, column: int, width: int = 1) -> Span:
    return Span.at(path, line, column, line, column + width)
