"""`nudge check --explain CODE`: the page of a code, read from docs/language.md.

The pages live in the language reference (section "Every code, explained"), so that the
explanation a user reads in the terminal is the one the docs show and the docs' tests check.
"""

from __future__ import annotations

import re
from pathlib import Path

from .diagnostics import CODES

DOC = Path(__file__).resolve().parents[1] / "docs" / "language.md"
_HEADING = re.compile(r"^#### `([EW]\d{3})`", re.MULTILINE)


def pages(text: str) -> dict[str, str]:
    """Every code's page: from its `#### `CODE`` heading to the next heading."""
    out = {}
    for match in _HEADING.finditer(text):
        rest = text[match.start():]
        body = rest.index("\n") + 1 if "\n" in rest else len(rest)
        stop = re.compile(r"^#{2,4} ", re.MULTILINE).search(rest, body)
        out[match.group(1)] = rest[:stop.start() if stop else len(rest)].strip()
    return out


def explain(code: str) -> str | None:
    """The page of `code`, or None for a code that does not exist."""
    code = code.upper()
    if code not in CODES:
        return None
    if DOC.is_file():
        page = pages(DOC.read_text(encoding="utf-8")).get(code)
        if page:
            return page
    return f"{code}: {CODES[code]}\n\n(docs/language.md, which explains every code, is not " \
           "installed here)"
