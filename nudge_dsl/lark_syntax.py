"""The lark grammar: its LALR parser, built once per process (and kept between runs), the
transformer from lark's tree to `ast` nodes, and lark's syntax errors said in words.

Imported only to parse a text whose tree is not kept (`parser.parse_text`).
"""

from __future__ import annotations

import hashlib
import re
from functools import cache
from importlib.resources import files
from pathlib import Path

import lark
from lark import Lark, Token, Transformer, v_args
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from . import ast, parse_cache
from .diagnostics import Diagnostic, Edit, Fix, Note, RuleSyntaxError, point_span
from .keywords import KEYWORDS
from .units import UNIT_SYMBOLS, suggest_unit, unit_suggestion_is_certain

# How each terminal of the grammar is said to a person.
_WORDS: dict[str, str] = {
    "NAME": "a name",
    "NUMBER": "a number",
    "UNIT": "a unit",
    "STRING": 'a quoted "description"',
    "VERY": "'very'",
    "SOMEWHAT": "'somewhat'",
    "RULE": "'rule'",
    "REFLEX": "'reflex'",
    "IS_NOT": "'not'",
    "_NOT": "'not'",
    "_AND": "'and'",
    "_OR": "'or'",
    "WEIGHT": "'weight'",
    "CIRCULAR": "'circular'",
    "LBRACE": "'{'",
    "RBRACE": "'}'",
    "LPAR": "'('",
    "RPAR": "')'",
    "LSQB": "'['",
    "RSQB": "']'",
    "COMMA": "','",
    "COLON": "':'",
    "EQUAL": "'='",
    "CLOSED": "'closed'",
    "OPEN": "'open'",
    "CORNER": "'corner'",
    "POINT": "'point'",
    "PATH": "'path'",
    "LIMIT_SIDE": "'most' or 'least'",
    "PLUS": "'+'",
    "MINUS": "'-'",
    "STAR": "'*'",
    "SLASH": "'/'",
    "DOT": "'.'",
    "$END": "the end of the file",
}



def _cache_file(grammar: str) -> str | bool:
    """Where the built parser is kept between runs (building it is most of a cold load):
    the user's cache folder, keyed by the grammar's text; no cache if that is not writable."""
    base = parse_cache.cache_base()
    try:
        base.mkdir(parents=True, exist_ok=True)
    except OSError:
        return False
    digest = hashlib.sha256(grammar.encode()).hexdigest()[:16]
    return str(base / f"grammar-{digest}-lark{lark.__version__}.cache")


@cache
def _parser() -> Lark:
    grammar = files(__package__).joinpath("nudge.lark").read_text(encoding="utf-8")
    return Lark(
        grammar,
        parser="lalr",
        lexer="contextual",
        propagate_positions=True,
        maybe_placeholders=True,
        cache=_cache_file(grammar),
    )


def parse_items(text: str, path: Path) -> list:
    """The file's top-level `ast` items; `RuleSyntaxError` with the error in words."""
    try:
        return _ToAst(path).transform(_parser().parse(text))
    except UnexpectedInput as error:
        raise RuleSyntaxError([_describe(error, text, path)]) from None


def _words(expected: set[str]) -> str:
    said = sorted({_WORDS.get(name, _literal(name)) for name in expected})
    if len(said) > 8:
        said = said[:8] + ["..."]
    if len(said) == 1:
        return said[0]
    return ", ".join(said[:-1]) + " or " + said[-1]


def _literal(terminal: str) -> str:
    """Anonymous keyword terminals are named after their text (`THEN` for "then")."""
    return f"'{terminal.lower()}'"


_TOKEN_RE = re.compile(r"#[^\n]*|\"[^\"\n]*\"|[A-Za-z_][A-Za-z0-9_]*|[+-]?(?:\d+\.?\d*|\.\d+)"
                       r"(?:[eE][+-]?\d+)?|\S")


def _previous_tokens(text: str, line: int, column: int) -> list[tuple[str, int, int]]:
    """The tokens on `line` before `column` (word, line, col), comments dropped."""
    row = text.splitlines()[line - 1] if 0 < line <= len(text.splitlines()) else ""
    found = []
    for match in _TOKEN_RE.finditer(row[: max(column - 1, 0)]):
        if not match.group().startswith("#"):
            found.append((match.group(), line, match.start() + 1))
    return found


def _unknown_unit(text: str, path: Path, line: int, column: int, word: str) -> Diagnostic | None:
    """A name right after a number on one line was meant as a unit that we do not know."""
    before = _previous_tokens(text, line, column)
    if before and re.fullmatch(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?", before[-1][0]):
        if word not in KEYWORDS and re.fullmatch(r"[A-Za-z_]\w*", word):
            known = ", ".join(UNIT_SYMBOLS)
            span = point_span(path, line, column, len(word))
            meant = suggest_unit(word)
            if meant is None:
                return Diagnostic("E106", f"unknown unit '{word}'; known units: {known}", span)
            number = before[-1][0]
            return Diagnostic(
                "E106", f"unknown unit '{word}'; did you mean '{meant}'?", span,
                help=f"write '{number} {meant}'", notes=(Note(f"known units: {known}"),),
                fix=Fix(f"replace '{word}' with '{meant}'", (Edit(span, meant),),
                        safe=unit_suggestion_is_certain(word)))
    return None


def _accepted(error: UnexpectedToken) -> set[str]:
    """The terminals that would really have been accepted here.

    LALR merges look-aheads between states, so `error.expected` can list tokens that would
    fail one step later; asking the interactive parser gives the honest set.
    """
    parser = getattr(error, "interactive_parser", None)
    if parser is not None:
        try:
            accepted = set(parser.accepts())
        except Exception:  # noqa: BLE001 - fall back to lark's own list
            accepted = set()
        if accepted:
            return accepted
    return set(error.expected)


def _describe(error: UnexpectedInput, text: str, path: Path) -> Diagnostic:
    line = max(getattr(error, "line", 1) or 1, 1)
    column = max(getattr(error, "column", 1) or 1, 1)
    if isinstance(error, UnexpectedToken) and error.token.type != "$END":
        token: Token = error.token
        found = str(token)
        unit = _unknown_unit(text, path, line, column, found)
        if unit:
            return unit
        # `half_life: 6 sec` reads `sec` as the next setting's name; blame the word itself.
        before = _previous_tokens(text, line, column)
        if not before:
            lines = text.splitlines()
            prev_line = line - 1
            while prev_line >= 1 and not _previous_tokens(text, prev_line, 10**6):
                prev_line -= 1
            if prev_line >= 1:
                before = _previous_tokens(text, prev_line, len(lines[prev_line - 1]) + 1)
        if before:
            word, wline, wcol = before[-1]
            unit = _unknown_unit(text, path, wline, wcol, word)
            if unit:
                return unit
        message = f"expected {_words(_accepted(error))}, found '{found}'"
        return Diagnostic("E001", message, point_span(path, line, column, max(len(found), 1)))
    if isinstance(error, UnexpectedEOF) or (
        isinstance(error, UnexpectedToken) and error.token.type == "$END"
    ):
        lines = text.splitlines() or [""]
        line, column = len(lines), len(lines[-1]) + 1
        expected = set(getattr(error, "expected", ()) or ())
        message = "unexpected end of file" + (f"; expected {_words(expected)}" if expected else "")
        return Diagnostic("E001", message, point_span(path, line, column))
    if isinstance(error, UnexpectedCharacters):
        char = text[error.pos_in_stream] if 0 <= error.pos_in_stream < len(text) else "?"
        word_match = re.match(r"[A-Za-z_]\w*", text[error.pos_in_stream:])
        if word_match:
            unit = _unknown_unit(text, path, line, column, word_match.group())
            if unit:
                return unit
        allowed = set(error.allowed or ())
        shown = "a tab" if char == "\t" else repr(char)
        message = f"unexpected character {shown}" + (
            f"; expected {_words(allowed)}" if allowed else ""
        )
        return Diagnostic("E001", message, point_span(path, line, column))
    return Diagnostic("E001", "syntax error", point_span(path, line, column))


def _span(path: Path, meta) -> ast.Span:
    return ast.Span.at(path, meta.line, meta.column, meta.end_line, meta.end_column)


def _tspan(path: Path, token: Token) -> ast.Span:
    return ast.Span.at(path, token.line, token.column, token.end_line, token.end_column)


@v_args(meta=True)
class _ToAst(Transformer):
    """Builds `ast` nodes bottom-up; positions come from lark's `meta` and tokens."""

    def __init__(self, path: Path):
        super().__init__()
        self.path = path

    def _name(self, token: Token) -> ast.Name:
        return ast.Name.of(str(token), _tspan(self.path, token))

    @staticmethod
    def _doc(token: Token | None) -> str | None:
        return str(token)[1:-1] if token is not None else None

    def start(self, meta, items):
        return items

    def use_stmt(self, meta, children):
        return ast.Use(str(children[0])[1:-1], _span(self.path, meta))

    def logic_stmt(self, meta, children):
        return ast.Logic(self._name(children[0]), _span(self.path, meta))

    def quantity(self, meta, children):
        number, unit, tune = children
        # the quantity's own span stops at its unit: a diagnostic about the value points at
        # the value, one about its range at the range
        return ast.Quantity.of(float(number), str(unit) if unit is not None else None,
                               self._written(number, unit), tune, _tspan(self.path, number))

    def tune_range(self, meta, children):
        low, low_unit, high, high_unit = children
        return ast.TuneRange(float(low), str(low_unit) if low_unit is not None else None,
                             float(high), str(high_unit) if high_unit is not None else None,
                             _span(self.path, meta), self._written(low, low_unit),
                             self._written(high, high_unit))

    def _written(self, number: Token, unit: Token | None) -> ast.Span:
        end = unit if unit is not None else number
        return ast.Span.at(self.path, number.line, number.column, end.end_line, end.end_column)

    def domain(self, meta, children):
        return (children[0], children[1])

    def set_decl(self, meta, children):
        name, shape, *args = children
        args = tuple(arg for arg in args if arg is not None)
        return ast.SetDecl(self._name(name), self._name(shape), args, _span(self.path, meta))

    def set_block(self, meta, children):
        return tuple(children)

    def rate_of(self, meta, children):
        return self._name(children[0])

    def numeric_spec(self, meta, children):
        rate_of, domain, circular, sets = children
        return {"rate_of": rate_of, "domain": domain, "circular": circular is not None,
                "sets": sets or ()}

    def categorical_spec(self, meta, children):
        return {"values": tuple(self._name(t) for t in children if t is not None)}

    def feature_decl(self, meta, children):
        name, doc, definition, spec = children
        return ast.FeatureDecl(self._name(name), self._doc(doc), _span(self.path, meta),
                               definition=definition, **(spec or {}))

    def definition(self, meta, children):
        return children[0]

    def parameter_decl(self, meta, children):
        name, doc, domain, default = children
        return ast.ParameterDecl(self._name(name), self._doc(doc), domain, _span(self.path, meta),
                                 default=default)

    # ---- families -------------------------------------------------------------------------
    def family_decl(self, meta, children):
        name, doc, *body = children
        pick = lambda kind: tuple(b for b in body if isinstance(b, kind))  # noqa: E731
        return ast.FamilyDecl(
            self._name(name), self._doc(doc), tuple(b for b in body if isinstance(b, ast.Name)),
            pick(ast.FamilySetting), pick(ast.VertexDecl), pick(ast.SegmentDecl),
            pick(ast.LimitDecl), _span(self.path, meta))

    def family_flag(self, meta, children):
        return self._name(children[0])

    def family_setting(self, meta, children):
        key, value = children
        if isinstance(value, Token) and value.type == "STRING":
            value = str(value)[1:-1]
        return ast.FamilySetting(self._name(key), value, _span(self.path, meta))

    def name_list(self, meta, children):
        return tuple(self._name(t) for t in children)

    def vertex_decl(self, meta, children):
        kind, name, (x, z) = children
        return ast.VertexDecl(str(kind) == "corner", self._name(name), x, z,
                              _span(self.path, meta))

    def point(self, meta, children):
        return (children[0], children[1])

    def segment_decl(self, meta, children):
        name, start, end, around = children
        return ast.SegmentDecl(self._name(name), self._name(start), self._name(end),
                               _span(self.path, meta), around=around)

    def limit_decl(self, meta, children):
        parameter, side, bound = children
        return ast.LimitDecl(self._name(parameter), str(side), bound, _span(self.path, meta))

    def workspace_decl(self, meta, children):
        doc, x, z = children
        return ast.WorkspaceDecl(self._doc(doc), x, z, _span(self.path, meta))

    # ---- expressions ----------------------------------------------------------------------
    def ref(self, meta, children):
        return ast.Ref(self._name(children[0]), _span(self.path, meta))

    def call(self, meta, children):
        function, *args = children
        return ast.Call(self._name(function), tuple(args), _span(self.path, meta))

    def neg(self, meta, children):
        return ast.Unary(children[0], _span(self.path, meta))

    def _binary(self, op: str, meta, children):
        return ast.Binary(op, children[0], children[1], _span(self.path, meta))

    def add(self, meta, children):
        return self._binary("+", meta, children)

    def sub(self, meta, children):
        return self._binary("-", meta, children)

    def mul(self, meta, children):
        return self._binary("*", meta, children)

    def div(self, meta, children):
        return self._binary("/", meta, children)

    def target(self, meta, children):
        token = children[0]
        return None if token.type == "PATH" else self._name(token)

    def segment_ref(self, meta, children):
        return (self._name(children[0]), self._name(children[1]))

    def _geometry(self, primitive: str, meta, **fields):
        return ast.Geometry(primitive, _span(self.path, meta), **fields)

    def distance_corner(self, meta, children):
        return self._geometry("distance_corner", meta, target=children[-1])

    def distance_segment(self, meta, children):
        family, segment = children[0]
        return self._geometry("distance_segment", meta, target=family, segment=segment)

    def distance_path(self, meta, children):
        return self._geometry("distance_path", meta, target=children[0])

    def angle_segment(self, meta, children):
        family, segment = children[0]
        return self._geometry("angle_segment", meta, target=family, segment=segment)

    def angle_normal(self, meta, children):
        return self._geometry("angle_normal", meta, target=children[0])

    def length_nearest(self, meta, children):
        return self._geometry("length_nearest", meta, target=children[0])

    def nearest_corner(self, meta, children):
        return self._geometry("nearest_corner", meta, target=children[-1])

    def nearest_segment(self, meta, children):
        return self._geometry("nearest_segment", meta, target=children[0])

    def against_previous(self, meta, children):
        return self._geometry("against_previous", meta, feature=self._name(children[0]))

    def previous_value(self, meta, children):
        return self._geometry("previous_value", meta, feature=self._name(children[0]))

    def shape_kind(self, meta, children):
        return "shape"

    def parameter_kind(self, meta, children):
        return "parameter"

    def signed_kind(self, meta, children):
        return "signed"

    def sensor_kind(self, meta, children):
        return "sensor"

    def agent_decl(self, meta, children):
        kind, name, doc, *body = children
        settings = tuple(b for b in body if isinstance(b, ast.Setting))
        rules = tuple(b for b in body if isinstance(b, ast.Rule))
        return ast.AgentDecl(kind, self._name(name), self._doc(doc), settings, rules,
                             _span(self.path, meta))

    def setting_key(self, meta, children):
        return children[0]  # a NAME, or the keyword token `parameter` or `logic`

    def setting(self, meta, children):
        key, value = children
        if isinstance(value, Token):
            value = self._name(value)
        return ast.Setting.of(self._name(key), value, _span(self.path, meta))

    def rule(self, meta, children):
        kind, name, condition, action, _weight_kw, weight = children
        return ast.Rule.of(str(kind), self._name(name) if name is not None else None,
                           condition, action, weight, _span(self.path, meta))

    def _confidence(self, verb: str, meta, children):
        return ast.Confidence.of(verb, children[0], _span(self.path, meta))

    def excite(self, meta, children):
        return self._confidence("excite", meta, children)

    def inhibit(self, meta, children):
        return self._confidence("inhibit", meta, children)

    def dampen(self, meta, children):
        return self._confidence("dampen", meta, children)

    def level(self, meta, children):
        return self._confidence("level", meta, children)

    def scale(self, meta, children):
        return (children[0], self._name(children[1]))

    def limit(self, meta, children):
        return children[-1]

    def change(self, meta, children):
        parameter, by, scale, limit = children
        per, per_feature = scale if scale is not None else (None, None)
        return ast.Change(self._name(parameter), by, _span(self.path, meta), per=per,
                          per_feature=per_feature, at_most=limit)

    def test(self, meta, children):
        feature, negated, *rest = children
        *hedges, set_name = rest
        return ast.Test.of(self._name(feature), negated is not None,
                           tuple(self._name(h) for h in hedges), self._name(set_name),
                           _span(self.path, meta))

    def not_(self, meta, children):
        return ast.Not.of(children[0], _span(self.path, meta))

    def and_(self, meta, children):
        if len(children) == 1:
            return children[0]
        return ast.And.of(tuple(children), _span(self.path, meta))

    def or_(self, meta, children):
        if len(children) == 1:
            return children[0]
        return ast.Or.of(tuple(children), _span(self.path, meta))
