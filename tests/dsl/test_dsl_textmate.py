"""The TextMate grammar (editors/nudge.tmLanguage.json) against the shipped rule files.

TextMate grammars use Oniguruma regular expressions; the grammar keeps to the subset that
Python's `re` reads the same way, so a small matcher here can run it: at each point of a
line the pattern whose match starts first wins (the first listed on a tie), `include`s are
followed, and a `begin`/`end` rule scopes everything up to its end. Every non-whitespace
character of every shipped `rules/*.nudge` file must get a scope, and keywords, numbers,
units and comments must get theirs.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from nudge.dsl.keywords import KEYWORDS
from nudge.dsl.units import UNIT_SYMBOLS
from nudge.rules import rules_dir

GRAMMAR = json.loads((Path(__file__).resolve().parents[2] / "editors"
                      / "nudge.tmLanguage.json").read_text())


def _flatten(patterns: list[dict]) -> list[dict]:
    out = []
    for pattern in patterns:
        if "include" in pattern:
            out.extend(_flatten([GRAMMAR["repository"][pattern["include"].lstrip("#")]]))
        elif "patterns" in pattern and "begin" not in pattern:
            out.extend(_flatten(pattern["patterns"]))
        else:
            out.append(pattern)
    return out


RULES = _flatten(GRAMMAR["patterns"])


def _scopes(match: re.Match, rule: dict, key: str) -> list[tuple[int, int, str]]:
    out = []
    if rule.get("name") and key != "end":
        out.append((match.start(), match.end(), rule["name"]))
    for group, capture in rule.get(key, {}).items():
        if match.group(int(group)) is not None:
            out.append((match.start(int(group)), match.end(int(group)), capture["name"]))
    return out


def tokenize(line: str) -> list[tuple[int, int, str]]:
    """(start, end, scope) of the line's tokens, innermost scopes last."""
    out: list[tuple[int, int, str]] = []
    pos = 0
    while pos < len(line):
        best = None
        for rule in RULES:
            found = re.compile(rule.get("match") or rule["begin"]).search(line, pos)
            if found and found.end() > found.start() and (best is None
                                                          or found.start() < best[0].start()):
                best = (found, rule)
        if best is None:
            break
        found, rule = best
        if "match" in rule:
            out.extend(_scopes(found, rule, "captures"))
            pos = found.end()
            continue
        out.extend(_scopes(found, rule, "beginCaptures"))
        end = re.compile(rule["end"]).search(line, found.end())
        stop = end.end() if end else len(line)
        out.append((found.start(), stop, rule["name"]))
        if end:
            out.extend(_scopes(end, rule, "endCaptures"))
        pos = max(stop, found.end())
    return out


def scope_of(line: str, column: int) -> list[str]:
    return [scope for start, end, scope in tokenize(line) if start <= column < end]


@pytest.mark.parametrize("path", sorted(rules_dir().glob("*.nudge")), ids=lambda p: p.name)
def test_every_token_of_a_shipped_file_gets_a_scope(path):
    for number, line in enumerate(path.read_text().splitlines(), start=1):
        covered = set()
        for start, end, _ in tokenize(line):
            covered.update(range(start, end))
        bare = [i for i, char in enumerate(line) if not char.isspace() and i not in covered]
        assert not bare, f"{path.name}:{number}:{bare[0] + 1}: no scope for {line[bare[0]:]!r}"


def test_keywords_numbers_units_and_comments_get_their_own_scopes():
    for word in KEYWORDS:
        scopes = scope_of(f"{word} ", 0)
        assert scopes and not scopes[-1].startswith("variable"), (word, scopes)
    for unit in UNIT_SYMBOLS:
        line = f"x = 12 {unit}"
        assert "constant.numeric.nudge" in scope_of(line, 4)
        assert "keyword.other.unit.nudge" in scope_of(line, 7), unit
    assert scope_of("  # a comment is ok", 5) == ["comment.line.number-sign.nudge"]
    assert "string.quoted.double.nudge" in scope_of('feature f "the # is text"', 14)
    assert scope_of("logic: min_max", 8) == ["variable.other.nudge"]  # no unit `min` here
    assert "entity.name.type.nudge" in scope_of("feature width_pull in [0, 1]", 9)
