"""The family checks' verdicts, kept between runs beside the syntax trees.

Drawing every family over its parameter grid (E118 to E121) is most of checking the shipped
rules: 70 of 100 ms here, paid again by every `nudge sim`. Its answer depends only on what
the checker's key holds (where the family starts and its lines, every parameter's range,
default and unit, the workspace) and on the code, so it is kept under a digest of both, in
`<cache>/verdicts/` (see `parse_cache.cache_base`). Like a kept tree it is stored without
the file's path and given the path it is loaded for, so copies of a folder share it. Plain
JSON, so nothing read back can run; anything unreadable is a miss and the family is drawn
again. `NUDGE_PARSE_CACHE=0` turns this off with the trees.
"""

from __future__ import annotations

import hashlib
import json
import sys
from functools import cache
from pathlib import Path

import numpy

from . import ast, parse_cache

FOLDER = "verdicts"

Verdict = tuple[str, str, ast.Span]  # (code, message, where)


@cache
def _code_digest() -> bytes:
    """Every module of the rule language, the grammar and numpy's version (the drawing is
    numpy's arithmetic): a change to any is a miss."""
    digest = hashlib.sha256(f"python {sys.version} numpy {numpy.__version__}".encode())
    package = Path(__file__).parent
    for source in sorted([*package.glob("*.py"), package / "nudge.lark"]):
        digest.update(source.name.encode() + source.read_bytes())
    return digest.digest()


def _entry(key: tuple) -> Path:
    name = hashlib.sha256(_code_digest() + repr(key).encode()).hexdigest()
    return parse_cache.cache_base() / FOLDER / name[:2] / f"{name[2:]}.json"


def load(key: tuple, path: Path) -> list[Verdict] | None:
    """The kept verdicts for `key`, in the file at `path`, or None."""
    if not parse_cache.enabled():
        return None
    try:
        rows = json.loads(_entry(key).read_text(encoding="utf-8"))
    except (OSError, ValueError):  # missing or corrupt: draw again
        return None
    if not isinstance(rows, list) or not all(map(_is_row, rows)):
        return None
    return [(code, message, ast.Span.at(path, *where)) for code, message, *where in rows]


def _is_row(row) -> bool:
    """[code, message, line, column, end_line, end_column], as `store` writes it."""
    return (isinstance(row, list) and len(row) == 6 and isinstance(row[0], str)
            and isinstance(row[1], str) and all(type(number) is int for number in row[2:]))


def store(key: tuple, verdicts: list[Verdict]) -> None:
    """Keep them (every span in one file, which is not kept); silently nothing if the cache
    folder is not writable."""
    if not parse_cache.enabled():
        return
    rows = [[code, message, where.line, where.column, where.end_line, where.end_column]
            for code, message, where in verdicts]
    try:
        parse_cache.write_whole(_entry(key), json.dumps(rows).encode("utf-8"))
    except OSError:
        return
