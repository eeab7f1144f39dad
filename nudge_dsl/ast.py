"""The syntax tree of a rule file.

Every node is a frozen dataclass that carries the `Span` it was parsed from, so that every
later stage (checker, compiler, explanations) can point back at the exact source text.
Values stay as written (number and unit); conversion to SI happens in `units`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from operator import itemgetter
from pathlib import Path


class _Node:
    """Equality, hash and repr for every dataclass node, written once: the dataclass
    decorator would generate and compile each of them for each of the 28 node classes at
    import (a third of this module's import time, which every command pays)."""

    __slots__ = ()

    def _fields(self) -> tuple:
        return tuple([getattr(self, name) for name in self.__match_args__])

    def __eq__(self, other):
        if other.__class__ is not self.__class__:
            return NotImplemented
        return self._fields() == other._fields()

    def __hash__(self):
        return hash(self._fields())

    def __repr__(self) -> str:
        inner = ", ".join(f"{name}={getattr(self, name)!r}" for name in self.__match_args__)
        return f"{type(self).__name__}({inner})"


class Span(tuple):
    """Where a node stands in its file: 1-based lines and columns, end exclusive.

    A tuple, not a dataclass like the other nodes: spans are half of a tree's nodes, and a
    tuple with no constructor of its own is rebuilt from a kept tree (parse_cache.py) by the
    unpickler's C code alone, four times faster than a dataclass. So it is made with
    `Span.at(...)`, never `Span(...)`.
    """

    __slots__ = ()
    __match_args__ = ("path", "line", "column", "end_line", "end_column")

    @classmethod
    def at(cls, path: Path, line: int, column: int, end_line: int, end_column: int) -> Span:
        return tuple.__new__(cls, (path, line, column, end_line, end_column))

    path = property(itemgetter(0), doc="the file (a Path)")
    line = property(itemgetter(1), doc="the first line, from 1")
    column = property(itemgetter(2), doc="the first column, from 1")
    end_line = property(itemgetter(3), doc="the last line")
    end_column = property(itemgetter(4), doc="the column just past the end")

    def __repr__(self) -> str:
        return (f"Span(path={self.path!r}, line={self.line}, column={self.column}, "
                f"end_line={self.end_line}, end_column={self.end_column})")


class Name(tuple):
    """A name as written, where it was written. A tuple for the reason `Span` is one (a
    name is a quarter of a tree's nodes): made with `Name.of(text, span)`."""

    __slots__ = ()
    __match_args__ = ("text", "span")

    @classmethod
    def of(cls, text: str, span: Span) -> Name:
        return tuple.__new__(cls, (text, span))

    text = property(itemgetter(0), doc="the name as written")
    span = property(itemgetter(1), doc="where it is written")

    def __repr__(self) -> str:
        return f"Name(text={self.text!r}, span={self.span!r})"


class _TupleNode(tuple):
    """A node that is a tuple of its fields, for the reason `Span` is one: conditions,
    rules, quantities and confidences are nine in ten of a tree's other nodes, and a tuple
    with no constructor of its own is rebuilt from a kept tree by the unpickler's C code,
    with no Python call. Made with `Cls.of(field, ...)`, every field given in order. Unlike
    a plain tuple, it equals only a node of its own class (an `And` is never the `Or` of
    the same operands)."""

    __slots__ = ()
    __match_args__: tuple[str, ...] = ()

    def __init_subclass__(cls, **kwargs) -> None:
        super().__init_subclass__(**kwargs)
        for index, name in enumerate(cls.__match_args__):
            setattr(cls, name, property(itemgetter(index)))

    @classmethod
    def of(cls, *fields):
        if len(fields) != len(cls.__match_args__):
            raise TypeError(f"{cls.__name__}.of takes {len(cls.__match_args__)} fields "
                            f"({', '.join(cls.__match_args__)}), got {len(fields)}")
        return tuple.__new__(cls, fields)

    def __eq__(self, other):
        return type(other) is type(self) and tuple.__eq__(self, other)

    def __ne__(self, other):
        return not self == other

    __hash__ = tuple.__hash__

    def __repr__(self) -> str:
        inner = ", ".join(f"{name}={value!r}" for name, value in zip(self.__match_args__, self,
                                                                      strict=True))
        return f"{type(self).__name__}({inner})"


@dataclass(frozen=True, slots=True, eq=False, repr=False)
class TuneRange(_Node):
    """`tune [low, high]` after a number: where a tuner may move it. A bound written bare
    has unit None and takes the number's unit."""

    low: float
    low_unit: str | None
    high: float
    high_unit: str | None
    span: Span
    low_span: Span
    high_span: Span


class Quantity(_TupleNode):
    """A number as written, with its unit symbol (None when written bare). `number` is the
    span of the digits alone, which a tuner rewrites in place. A tuple node:
    `Quantity.of(value, unit, span, tune, number)`."""

    __slots__ = ()
    __match_args__ = ("value", "unit", "span", "tune", "number")
    value: float
    unit: str | None
    span: Span
    tune: TuneRange | None
    number: Span | None


@dataclass(frozen=True, slots=True, eq=False, repr=False)
class Use(_Node):
    target: str
    span: Span


@dataclass(frozen=True, slots=True, eq=False, repr=False)
class Logic(_Node):
    name: Name
    span: Span


@dataclass(frozen=True, slots=True, eq=False, repr=False)
class SetDecl(_Node):
    name: Name
    shape: Name
    args: tuple[Quantity, ...]
    span: Span


# ---- expressions (family coordinates, computed features) ---------------------------------------


@dataclass(frozen=True, slots=True, eq=False, repr=False)
class Ref(_Node):
    """A parameter named in an expression."""

    name: Name
    span: Span


@dataclass(frozen=True, slots=True, eq=False, repr=False)
class Call(_Node):
    function: Name
    args: tuple[Expr, ...]
    span: Span


@dataclass(frozen=True, slots=True, eq=False, repr=False)
class Unary(_Node):
    operand: Expr
    span: Span


@dataclass(frozen=True, slots=True, eq=False, repr=False)
class Binary(_Node):
    op: str  # + - * /
    left: Expr
    right: Expr
    span: Span


@dataclass(frozen=True, slots=True, eq=False, repr=False)
class Geometry(_Node):
    """A geometric primitive of a computed feature, read on a family drawn with the current
    parameters (`target` None means the path being traced now)."""

    primitive: str  # distance_corner, distance_segment, distance_path, angle_segment, ...
    span: Span
    target: Name | None = None
    segment: Name | None = None  # with distance_segment and angle_segment
    feature: Name | None = None  # with against_previous


Expr = Quantity | Ref | Call | Unary | Binary | Geometry


def walk_expr(expr: Expr):
    """Every node of an expression, parents first."""
    yield expr
    if isinstance(expr, Call):
        for arg in expr.args:
            yield from walk_expr(arg)
    elif isinstance(expr, Unary):
        yield from walk_expr(expr.operand)
    elif isinstance(expr, Binary):
        yield from walk_expr(expr.left)
        yield from walk_expr(expr.right)


@dataclass(frozen=True, slots=True, eq=False, repr=False)
class FeatureDecl(_Node):
    """A named input. Numeric features have a domain and fuzzy sets; categorical ones a list
    of values, each of which is also its own crisp set. A feature with a `definition` is
    computed from the families' geometry instead of being published by preprocessing."""

    name: Name
    doc: str | None
    span: Span
    domain: tuple[Quantity, Quantity] | None = None
    circular: bool = False
    rate_of: Name | None = None
    sets: tuple[SetDecl, ...] = ()
    values: tuple[Name, ...] = ()
    definition: Expr | None = None

    @property
    def categorical(self) -> bool:
        return self.domain is None


@dataclass(frozen=True, slots=True, eq=False, repr=False)
class ParameterDecl(_Node):
    """A trajectory parameter that agents may act on, with its allowed range."""

    name: Name
    doc: str | None
    domain: tuple[Quantity, Quantity]
    span: Span
    default: Quantity | None = None


# ---- families ------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True, eq=False, repr=False)
class VertexDecl(_Node):
    corner: bool  # `corner` (the operator sees a corner) or `point`
    name: Name
    x: Expr
    z: Expr
    span: Span


@dataclass(frozen=True, slots=True, eq=False, repr=False)
class SegmentDecl(_Node):
    name: Name
    start: Name
    end: Name
    span: Span
    around: tuple[Expr, Expr] | None = None  # an arc about this centre


@dataclass(frozen=True, slots=True, eq=False, repr=False)
class LimitDecl(_Node):
    parameter: Name
    side: str  # "most" or "least"
    bound: Expr
    span: Span


@dataclass(frozen=True, slots=True, eq=False, repr=False)
class FamilySetting(_Node):
    key: Name
    value: Quantity | str | tuple[Name, ...]
    span: Span


@dataclass(frozen=True, slots=True, eq=False, repr=False)
class FamilyDecl(_Node):
    name: Name
    doc: str | None
    flags: tuple[Name, ...]  # `closed` / `open`
    settings: tuple[FamilySetting, ...]
    vertices: tuple[VertexDecl, ...]
    segments: tuple[SegmentDecl, ...]
    limits: tuple[LimitDecl, ...]
    span: Span


@dataclass(frozen=True, slots=True, eq=False, repr=False)
class WorkspaceDecl(_Node):
    """The part of the path plane every family must stay inside, as an x and a z range."""

    doc: str | None
    x: tuple[Quantity, Quantity]
    z: tuple[Quantity, Quantity]
    span: Span


class Test(_TupleNode):
    """`feature is [not] [hedges] set`. Conditions are tuple nodes: `Test.of(...)`."""

    __slots__ = ()
    __match_args__ = ("feature", "negated", "hedges", "set", "span")
    feature: Name
    negated: bool
    hedges: tuple[Name, ...]
    set: Name
    span: Span


class Not(_TupleNode):
    __slots__ = ()
    __match_args__ = ("operand", "span")
    operand: Condition
    span: Span


class And(_TupleNode):
    __slots__ = ()
    __match_args__ = ("operands", "span")
    operands: tuple[Condition, ...]
    span: Span


class Or(_TupleNode):
    __slots__ = ()
    __match_args__ = ("operands", "span")
    operands: tuple[Condition, ...]
    span: Span


Condition = Test | Not | And | Or


class Confidence(_TupleNode):
    """`excite`, `inhibit`, `dampen` (toward zero) or `level` (a sensor's output value).
    A tuple node: `Confidence.of(verb, amount, span)`."""

    __slots__ = ()
    __match_args__ = ("verb", "amount", "span")
    verb: str
    amount: Quantity
    span: Span


@dataclass(frozen=True, slots=True, eq=False, repr=False)
class Change(_Node):
    """A reflex's action: change a parameter at once, optionally scaled by a feature."""

    parameter: Name
    by: Quantity
    span: Span
    per: Quantity | None = None
    per_feature: Name | None = None
    at_most: Quantity | None = None


Action = Confidence | Change


class Rule(_TupleNode):
    """A tuple node: `Rule.of(kind, name, condition, action, weight, span)`."""

    __slots__ = ()
    __match_args__ = ("kind", "name", "condition", "action", "weight", "span")
    kind: str  # "rule" or "reflex"
    name: Name | None
    condition: Condition
    action: Action
    weight: Quantity | None
    span: Span

    def label(self, index: int) -> str:
        """The name shown in explanations: the written one, else its position."""
        return self.name.text if self.name else f"{self.kind}{index + 1}@{self.span.line}"


class Setting(_TupleNode):
    """A tuple node: `Setting.of(key, value, span)`."""

    __slots__ = ()
    __match_args__ = ("key", "value", "span")
    key: Name
    value: Quantity | Name | Action
    span: Span


@dataclass(frozen=True, slots=True, eq=False, repr=False)
class AgentDecl(_Node):
    kind: str  # "shape", "parameter", "signed", "sensor"
    name: Name
    doc: str | None
    settings: tuple[Setting, ...]
    rules: tuple[Rule, ...]
    span: Span


Item = Use | Logic | FeatureDecl | ParameterDecl | AgentDecl | FamilyDecl | WorkspaceDecl


@dataclass(frozen=True, slots=True, eq=False, repr=False)
class RuleFile(_Node):
    path: Path
    text: str
    items: tuple[Item, ...] = field(default=())

    def of_type(self, kind: type) -> list:
        return [item for item in self.items if isinstance(item, kind)]


def walk_tests(condition: Condition) -> list[Test]:
    """Every `Test` leaf of a condition, left to right. A list built with one stack, not
    nested generators: the checker walks every rule (400,000 calls for 10,000 agents)."""
    found: list[Test] = []
    stack = [condition]
    while stack:
        node = stack.pop()
        kind = type(node)
        if kind is Test:
            found.append(node)
        elif kind is Not:
            stack.append(node.operand)
        else:
            stack.extend(reversed(node.operands))
    return found


def quantities(node):
    """Every `Quantity` inside a node, a tree of these dataclasses and tuples."""
    if isinstance(node, Quantity):
        yield node
    elif isinstance(node, (Span, Name)):
        return
    elif isinstance(node, tuple):
        for child in node:
            yield from quantities(child)
    elif dataclasses.is_dataclass(node) and not isinstance(node, TuneRange):
        for item in dataclasses.fields(node):
            yield from quantities(getattr(node, item.name))


def _rebuilt_by_constructor(node) -> tuple:
    """How a node pickles: its class called with its fields. A frozen dataclass with slots
    otherwise restores each node field by field through `dataclasses.fields` (1.5 ms for a
    shape file's 330 nodes here); one call of the generated `__init__` takes half that,
    which is what reading back a kept tree costs (parse_cache.py)."""
    return type(node), node._fields()


# Every class a syntax tree is made of, by name: all a kept tree may name (parse_cache.py).
NODE_CLASSES: dict[str, type] = {
    value.__name__: value for value in list(vars().values())
    if isinstance(value, type) and value.__module__ == __name__
    and (dataclasses.is_dataclass(value) or value in (Span, Name)
         or (issubclass(value, _TupleNode) and value is not _TupleNode))}

for _node_class in NODE_CLASSES.values():
    if not dataclasses.is_dataclass(_node_class):
        continue  # Span, Name and the tuple nodes: tuples, which pickle in C
    if any(not item.init or item.kw_only for item in dataclasses.fields(_node_class)):
        raise TypeError(f"{_node_class.__name__}: every field of a node must be a "
                        "positional constructor argument, for it to pickle as a call")
    _node_class.__reduce__ = _rebuilt_by_constructor
del _node_class
