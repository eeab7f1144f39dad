"""Arithmetic in rule files: family coordinates and computed features.

An expression is checked once (every name resolves, every unit adds up) and then compiled to
a closure `f(params, geometry)`: `params` maps parameter names to SI values, and `geometry`
answers the geometric primitives of computed features (distance to a corner, nearest
segment, ...). This layer only calls `geometry`; the runtime knows how to answer it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

from . import ast
from .suggestions import suggest
from .units import ANGLE, DIMENSIONLESS, LENGTH, Dimension, describe, parse_unit

Closure = Callable[[Mapping[str, float], Callable | None], object]

# primitive -> the dimension it returns, or None for a categorical value
PRIMITIVES: dict[str, Dimension | None] = {
    "distance_corner": LENGTH, "distance_segment": LENGTH, "distance_path": LENGTH,
    "angle_segment": ANGLE, "angle_normal": ANGLE, "length_nearest": LENGTH,
    "nearest_corner": None, "nearest_segment": None, "against_previous": None,
    "previous_value": None,  # the type of the feature it reads
}
RELATIONS = ("none", "same", "opposite", "adjacent", "apart")  # values of `X against previous`
FUNCTIONS = ("min", "max", "abs", "sqrt", "sin", "cos", "tan")


@dataclass(frozen=True, slots=True)
class Checked:
    """What an expression gives: a dimension, or crisp values (categorical primitives)."""

    dimension: Dimension | None
    values: tuple[str, ...] = ()
    zero: bool = False  # a literal 0, which may be added to anything

    @property
    def categorical(self) -> bool:
        return self.dimension is None


def _add(a: Dimension, b: Dimension, sign: int = 1) -> Dimension:
    return tuple(x + sign * y for x, y in zip(a, b, strict=True))  # type: ignore[return-value]


def words(dimension: Dimension) -> str:
    word = describe(dimension)
    if word == "dimensionless":
        return "a plain number"
    return ("an " if word[:1] in "aeiou" else "a ") + word


class Typer:
    """Checks an expression against what a context allows; reports through `error`.

    `parameter(name_node)` returns the parameter's dimension or None (after reporting);
    `primitive(node)` returns the `Checked` of a geometric primitive or None (after
    reporting), or is None where primitives are not allowed (family coordinates).
    """

    def __init__(self, error: Callable[[str, str, ast.Span], None],
                 parameter: Callable[[ast.Name], Dimension | None],
                 primitive: Callable[[ast.Geometry], Checked | None] | None):
        self.error, self.parameter, self.primitive = error, parameter, primitive

    def check(self, expr: ast.Expr) -> Checked | None:
        if isinstance(expr, ast.Quantity):
            unit = parse_unit(expr.unit)
            return Checked(unit.dimension, zero=expr.value == 0 and expr.unit is None)
        if isinstance(expr, ast.Ref):
            dimension = self.parameter(expr.name)
            return None if dimension is None else Checked(dimension)
        if isinstance(expr, ast.Geometry):
            if self.primitive is None:
                self.error("E117", "a family's coordinates are numbers and parameters; "
                           "geometry such as this belongs in a computed feature", expr.span)
                return None
            return self.primitive(expr)
        if isinstance(expr, ast.Unary):
            inner = self._numeric(expr.operand)
            return inner and Checked(inner.dimension, zero=inner.zero)
        if isinstance(expr, ast.Binary):
            return self._binary(expr)
        return self._call(expr)

    def _numeric(self, expr: ast.Expr) -> Checked | None:
        checked = self.check(expr)
        if checked is not None and checked.categorical:
            self.error("E117", "a crisp value (a corner's or a segment's name) cannot be "
                       "computed with; it can only be a feature's whole definition", expr.span)
            return None
        return checked

    def _binary(self, expr: ast.Binary) -> Checked | None:
        left, right = self._numeric(expr.left), self._numeric(expr.right)
        if left is None or right is None:
            return None
        if expr.op in "+-":
            if left.zero:
                return right
            if right.zero or left.dimension == right.dimension:
                return left
            verb = "add" if expr.op == "+" else "subtract"
            bare = expr.right if right.dimension == DIMENSIONLESS else expr.left
            hint = (" (give the number a unit, such as '1 cm')"
                    if isinstance(bare, ast.Quantity) and bare.unit is None else "")
            self.error("E106", f"cannot {verb} {words(right.dimension)} and "
                       f"{words(left.dimension)}{hint}", expr.span)
            return None
        sign = 1 if expr.op == "*" else -1
        return Checked(_add(left.dimension, right.dimension, sign),
                       zero=left.zero and expr.op == "*")

    def _call(self, expr: ast.Call) -> Checked | None:
        name = expr.function.text
        if name not in FUNCTIONS:
            self.error("E101", f"unknown function '{name}'{suggest(name, FUNCTIONS)} "
                       f"(functions: {', '.join(FUNCTIONS)})", expr.function.span)
            return None
        args = [self._numeric(arg) for arg in expr.args]
        if any(a is None for a in args):
            return None
        if name in ("min", "max"):
            dims = {a.dimension for a in args if not a.zero} or {args[0].dimension}
            if len(dims) > 1:
                self.error("E106", f"{name}() needs values of one kind, got "
                           f"{' and '.join(sorted(words(d) for d in dims))}", expr.span)
                return None
            return Checked(dims.pop())
        if len(args) != 1:
            self.error("E117", f"{name}() takes one value, got {len(args)}", expr.span)
            return None
        (arg,) = args
        if name == "abs":
            return arg
        if name == "sqrt":
            if any(x % 2 for x in arg.dimension):
                self.error("E106", f"the square root of {words(arg.dimension)} has no unit",
                           expr.span)
                return None
            return Checked(tuple(x // 2 for x in arg.dimension))  # type: ignore[arg-type]
        if arg.dimension != ANGLE and not arg.zero:
            self.error("E106", f"{name}() takes an angle, got {words(arg.dimension)}",
                       expr.span)
            return None
        return Checked(DIMENSIONLESS)


def compile_expr(expr: ast.Expr) -> Closure:
    """A checked expression as a closure `f(params, geometry)`, in SI units."""
    if isinstance(expr, ast.Quantity):
        value = expr.value * parse_unit(expr.unit).scale
        return lambda p, g: value
    if isinstance(expr, ast.Ref):
        name = expr.name.text
        return lambda p, g: p[name]
    if isinstance(expr, ast.Geometry):
        key = (expr.primitive, expr.target.text if expr.target else None,
               expr.segment.text if expr.segment else None,
               expr.feature.text if expr.feature else None)
        return lambda p, g: g(key)
    if isinstance(expr, ast.Unary):
        inner = compile_expr(expr.operand)
        return lambda p, g: -inner(p, g)
    if isinstance(expr, ast.Binary):
        left, right = compile_expr(expr.left), compile_expr(expr.right)
        if expr.op == "+":
            return lambda p, g: left(p, g) + right(p, g)
        if expr.op == "-":
            return lambda p, g: left(p, g) - right(p, g)
        if expr.op == "*":
            return lambda p, g: left(p, g) * right(p, g)
        return lambda p, g: left(p, g) / right(p, g)
    args = [compile_expr(arg) for arg in expr.args]
    function = {"min": min, "max": max, "abs": abs, "sqrt": math.sqrt, "sin": math.sin,
                "cos": math.cos, "tan": math.tan}[expr.function.text]
    if len(args) == 1:
        (only,) = args
        return lambda p, g: function(only(p, g))
    return lambda p, g: function(*(a(p, g) for a in args))
