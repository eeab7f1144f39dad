"""Shapes are data: no family, corner or segment of the rule files is named in the engine's
Python (runtime/, sim/, sessions/, lab/).

Every name a family declaration gives (the family's own, its vertices', its segments') is
looked for in the Python of the engine, the simulated robots, the sessions and the lab: as
a string literal, or inside an identifier (`_rectangle`, `hypotenuse_distance`). Comments
and docstrings may explain the paper's shapes; code may not depend on them.
"""

from __future__ import annotations

import io
import re
import tokenize
from pathlib import Path

from nudge.runtime.paths import shipped_catalog

ROOT = Path(__file__).resolve().parents[2]
# one-letter or generic words that a family may use as a name without meaning a shape
GENERIC = {"top", "bottom", "left", "right", "lift", "across", "lower"}
# words that are code for something else: a force profile of impulse scripts (a triangle
# wave), and external APIs reached as attributes (np.cross, mujoco's mju_cross)
OTHER_MEANING = {"triangle"}


def declared_names() -> set[str]:
    names: set[str] = set()
    for family in shipped_catalog().families.values():
        names.add(family.name)
        names.update(v.name for v in family.vertices)
        names.update(p.name for p in family.pieces if p.name)
    return names


def code_tokens(path: Path):
    """(kind, text, line) of the names and string literals that are code, not docstrings."""
    tokens = list(tokenize.generate_tokens(io.StringIO(path.read_text()).readline))
    previous, previous_text = tokenize.NEWLINE, ""
    for tok in tokens:
        if tok.type == tokenize.STRING and previous in (tokenize.NEWLINE, tokenize.INDENT,
                                                        tokenize.DEDENT, tokenize.NL):
            previous = tok.type  # a docstring or a bare string statement: prose
            continue
        external = previous_text == "." or tok.string.startswith("mju_")
        if tok.type in (tokenize.NAME, tokenize.STRING) and not external:
            yield tok.type, tok.string, tok.start[0]
        if tok.type not in (tokenize.COMMENT, tokenize.NL):
            previous, previous_text = tok.type, tok.string


def test_no_declared_name_is_code_in_runtime_or_sim():
    names = declared_names()
    shape_words = {n for n in names if n not in GENERIC and len(n) > 3}
    assert {"rectangle", "triangle", "cross", "pick", "hypotenuse"} <= names | shape_words
    found = []
    for folder in ("runtime", "sim", "sessions", "lab"):
        for path in sorted((ROOT / folder).rglob("*.py")):
            for kind, text, line in code_tokens(path):
                if kind == tokenize.STRING:
                    literal = text.strip("rbfRBF").strip("\"'")
                    if literal in shape_words and literal not in OTHER_MEANING:
                        found.append(f"{path.relative_to(ROOT)}:{line}: {text}")
                else:
                    parts = set(re.split(r"_+", text.lower())) | {text.lower()}
                    hits = parts & shape_words
                    if hits:
                        found.append(f"{path.relative_to(ROOT)}:{line}: {text}")
    assert not found, "\n".join(found)
