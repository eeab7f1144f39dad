"""What a name in a rule file refers to: for hover, go-to-definition, completion and outline.

Editors ask about a position in a file that may not check (it is being typed), so this works
on the parsed files alone, not on a checked `Program`: every file that parses, with the files
it `use`s, gives its definitions. Positions are 1-based lines and columns, as in `ast.Span`.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from . import ast
from .fuzzy import HEDGES, SHAPES
from .keywords import KEYWORDS
from .loader import Loaded, load
from .units import UNIT_SYMBOLS


@dataclass(frozen=True, slots=True)
class Symbol:
    """A definition: its kind (feature, set, value, parameter, agent, family, rule), its name,
    where its name stands, the span of the whole definition, and a text for hover."""

    kind: str
    name: str
    span: ast.Span
    extent: ast.Span
    detail: str
    children: tuple[Symbol, ...] = ()


@dataclass(slots=True)
class Index:
    """Every definition the loaded files make, by kind and name."""

    loaded: Loaded
    by_name: dict[tuple[str, str], Symbol] = field(default_factory=dict)
    sets: dict[str, dict[str, Symbol]] = field(default_factory=dict)  # feature -> set -> sym
    outline: dict[Path, list[Symbol]] = field(default_factory=dict)  # resolved path -> top

    def file(self, path: Path) -> ast.RuleFile | None:
        key = path.resolve()
        return next((f for f in self.loaded.files if f.path.resolve() == key), None)

    def names(self, kind: str) -> list[str]:
        return sorted(name for k, name in self.by_name if k == kind)


def build(paths: Iterable[Path], *, roots: Iterable[Path] = (),
          overlay: dict[Path, str] | None = None) -> Index:
    """The definitions of the files at `paths` and of everything they use."""
    index = Index(load(list(paths), roots=roots, overlay=overlay))
    for rule_file in index.loaded.files:
        top = [_item_symbol(index, item) for item in rule_file.items]
        index.outline[rule_file.path.resolve()] = [s for s in top if s is not None]
    return index


def _text_of(quantity: ast.Quantity) -> str:
    return f"{quantity.value:g}" + (f" {quantity.unit}" if quantity.unit else "")


def _item_symbol(index: Index, item) -> Symbol | None:
    if isinstance(item, ast.FeatureDecl):
        return _feature_symbol(index, item)
    if isinstance(item, ast.ParameterDecl):
        lo, hi = item.domain
        detail = (f"parameter {item.name.text} in [{_text_of(lo)}, {_text_of(hi)}]"
                  + (f", default {_text_of(item.default)}" if item.default else "")
                  + (f"\n\n{item.doc}" if item.doc else ""))
        return _add(index, Symbol("parameter", item.name.text, item.name.span, item.span, detail))
    if isinstance(item, ast.AgentDecl):
        rules = tuple(Symbol("rule", r.label(i), r.name.span if r.name else r.span, r.span,
                             f"{r.kind} {r.label(i)}") for i, r in enumerate(item.rules))
        settings = ", ".join(f"{s.key.text}" for s in item.settings)
        detail = (f"{item.kind} agent {item.name.text}" + (f"\n\n{item.doc}" if item.doc else "")
                  + f"\n\nsettings: {settings}; {len(item.rules)} rules")
        return _add(index, Symbol("agent", item.name.text, item.name.span, item.span, detail,
                                  rules))
    if isinstance(item, ast.FamilyDecl):
        corners = ", ".join(v.name.text for v in item.vertices)
        detail = (f"family {item.name.text}" + (f"\n\n{item.doc}" if item.doc else "")
                  + f"\n\nvertices: {corners}")
        return _add(index, Symbol("family", item.name.text, item.name.span, item.span, detail))
    return None


def _feature_symbol(index: Index, decl: ast.FeatureDecl) -> Symbol:
    name = decl.name.text
    children = []
    if decl.categorical:
        head = f"feature {name} one of {{{', '.join(v.text for v in decl.values)}}}"
        for value in decl.values:
            children.append(Symbol("value", value.text, value.span, value.span,
                                   f"value {value.text} of {name}"))
    else:
        lo, hi = decl.domain
        head = (f"feature {name}" + (f" = rate of {decl.rate_of.text}" if decl.rate_of else "")
                + f" in [{_text_of(lo)}, {_text_of(hi)}]" + (" circular" if decl.circular
                                                             else ""))
        for set_decl in decl.sets:
            args = ", ".join(_text_of(a) for a in set_decl.args)
            children.append(Symbol("set", set_decl.name.text, set_decl.name.span, set_decl.span,
                                   f"set {set_decl.name.text} of {name} = "
                                   f"{set_decl.shape.text}({args})"))
    index.sets[name] = {c.name: c for c in children}
    lines = [head]
    if decl.doc:
        lines.append(decl.doc)
    if decl.definition is not None:
        lines.append("computed from the families' geometry")
    if children:
        lines.append("\n".join(f"- {c.name}: {c.detail.split(' = ', 1)[-1]}" if c.kind == "set"
                               else f"- {c.name}" for c in children))
    return _add(index, Symbol("feature", name, decl.name.span, decl.span, "\n\n".join(lines),
                              tuple(children)))


def _add(index: Index, symbol: Symbol) -> Symbol:
    index.by_name.setdefault((symbol.kind, symbol.name), symbol)
    return symbol


def _inside(span: ast.Span, line: int, column: int) -> bool:
    return (span.line, span.column) <= (line, column) < (span.end_line, span.end_column) or (
        (span.end_line, span.end_column) == (line, column))


def symbol_at(index: Index, path: Path, line: int, column: int) -> tuple[Symbol, ast.Span] | None:
    """The definition that the name at (line, column) of `path` refers to, and the span of
    that name; None on anything else."""
    rule_file = index.file(path)
    if rule_file is None:
        return None
    for item in rule_file.items:
        for name, kind, owner in _references(item):
            if _inside(name.span, line, column):
                found = (index.sets.get(owner or "", {}).get(name.text) if kind == "set"
                         else index.by_name.get((kind, name.text)))
                return (found, name.span) if found is not None else None
    return None


def _references(item) -> Iterable[tuple[ast.Name, str, str | None]]:
    """(name, kind, feature it belongs to) for every name an item defines or refers to."""
    if isinstance(item, ast.FeatureDecl):
        yield item.name, "feature", None
        for set_decl in item.sets:
            yield set_decl.name, "set", item.name.text
        for value in item.values:
            yield value, "set", item.name.text
        if item.rate_of is not None:
            yield item.rate_of, "feature", None
        if item.definition is not None:
            for node in ast.walk_expr(item.definition):
                if isinstance(node, ast.Ref):
                    yield node.name, "parameter", None
                elif isinstance(node, ast.Geometry):
                    if node.target is not None:
                        yield node.target, "family", None
                    if node.feature is not None:
                        yield node.feature, "feature", None
    elif isinstance(item, ast.ParameterDecl | ast.FamilyDecl):
        yield item.name, "parameter" if isinstance(item, ast.ParameterDecl) else "family", None
    elif isinstance(item, ast.AgentDecl):
        yield item.name, "agent", None
        for setting in item.settings:
            if isinstance(setting.value, ast.Name):
                kind = {"parameter": "parameter", "votes_for": "family"}.get(setting.key.text)
                if kind:
                    yield setting.value, kind, None
        for rule in item.rules:
            for test in ast.walk_tests(rule.condition):
                yield test.feature, "feature", None
                yield test.set, "set", test.feature.text
            if isinstance(rule.action, ast.Change):
                yield rule.action.parameter, "parameter", None
                if rule.action.per_feature is not None:
                    yield rule.action.per_feature, "feature", None


_AFTER_IS = re.compile(r"\b([A-Za-z_]\w*)\s+is(?:\s+not)?(?:\s+(?:very|somewhat))*\s+(\w*)$")
_AFTER_NUMBER = re.compile(r"(?:^|[\s(\[,=:])[+-]?(?:\d+\.?\d*|\.\d+)\s+(\w*)$")


@dataclass(frozen=True, slots=True)
class Completion:
    label: str
    kind: str  # feature, set, value, hedge, unit, keyword, parameter
    detail: str = ""


def complete(index: Index, path: Path, line_text: str, column: int) -> list[Completion]:
    """What may be typed at `column` (1-based, the cursor) of a line: a feature's sets and
    the hedges after `feature is`, a unit after a number, else names and keywords."""
    before = line_text[:column - 1]
    after_is = _AFTER_IS.search(before)
    if after_is:
        feature = after_is.group(1)
        sets = [Completion(s.name, s.kind, s.detail) for s in index.sets.get(feature, {}).values()]
        hedges = [Completion(h, "hedge", f"hedge: {h}") for h in HEDGES]
        return sets + hedges + [Completion("not", "keyword")]
    if _AFTER_NUMBER.search(before):
        return [Completion(u, "unit") for u in UNIT_SYMBOLS]
    out = [Completion(n, "feature", index.by_name[("feature", n)].detail.split("\n")[0])
           for n in index.names("feature")]
    out += [Completion(n, "parameter") for n in index.names("parameter")]
    out += [Completion(n, "family") for n in index.names("family")]
    out += [Completion(s, "function", "membership shape") for s in SHAPES]
    out += [Completion(k, "keyword") for k in sorted(KEYWORDS)]
    return out
