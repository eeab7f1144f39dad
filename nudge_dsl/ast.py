"""The syntax tree of a rule file.

Every node is a frozen dataclass that carries the `Span` it was parsed from, so that every
later stage (checker, compiler, explanations) can point back at the exact source text.
Values stay as written (number and unit); conversion to SI happens in `units`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path


@dataclass(frozen=True, slots=True)
class Span:
    """Where a node stands in its file: 1-based lines and columns, end exclusive."""

    path: Path
    line: int
    column: int
    end_line: int
    end_column: int


@dataclass(frozen=True, slots=True)
class Name:
    text: str
    span: Span


@dataclass(frozen=True, slots=True)
class Quantity:
    """A number as written, with its unit symbol (None when written bare)."""

    value: float
    unit: str | None
    span: Span


@dataclass(frozen=True, slots=True)
class Use:
    target: str
    span: Span


@dataclass(frozen=True, slots=True)
class Logic:
    name: Name
    span: Span


@dataclass(frozen=True, slots=True)
class SetDecl:
    name: Name
    shape: Name
    args: tuple[Quantity, ...]
    span: Span


@dataclass(frozen=True, slots=True)
class FeatureDecl:
    """A named input. Numeric features have a domain and fuzzy sets; categorical ones a list
    of values, each of which is also its own crisp set."""

    name: Name
    doc: str | None
    span: Span
    domain: tuple[Quantity, Quantity] | None = None
    circular: bool = False
    rate_of: Name | None = None
    sets: tuple[SetDecl, ...] = ()
    values: tuple[Name, ...] = ()

    @property
    def categorical(self) -> bool:
        return self.domain is None


@dataclass(frozen=True, slots=True)
class ParameterDecl:
    """A trajectory parameter that agents may act on, with its allowed range."""

    name: Name
    doc: str | None
    domain: tuple[Quantity, Quantity]
    span: Span


@dataclass(frozen=True, slots=True)
class Test:
    """`feature is [not] [hedges] set`."""

    feature: Name
    negated: bool
    hedges: tuple[Name, ...]
    set: Name
    span: Span


@dataclass(frozen=True, slots=True)
class Not:
    operand: Condition
    span: Span


@dataclass(frozen=True, slots=True)
class And:
    operands: tuple[Condition, ...]
    span: Span


@dataclass(frozen=True, slots=True)
class Or:
    operands: tuple[Condition, ...]
    span: Span


Condition = Test | Not | And | Or


@dataclass(frozen=True, slots=True)
class Confidence:
    """`excite`, `inhibit`, `dampen` (toward zero) or `level` (a sensor's output value)."""

    verb: str
    amount: Quantity
    span: Span


@dataclass(frozen=True, slots=True)
class Change:
    """A reflex's action: change a parameter at once, optionally scaled by a feature."""

    parameter: Name
    by: Quantity
    span: Span
    per: Quantity | None = None
    per_feature: Name | None = None
    at_most: Quantity | None = None


Action = Confidence | Change


@dataclass(frozen=True, slots=True)
class Rule:
    kind: str  # "rule" or "reflex"
    name: Name | None
    condition: Condition
    action: Action
    weight: Quantity | None
    span: Span

    def label(self, index: int) -> str:
        """The name shown in explanations: the written one, else its position."""
        return self.name.text if self.name else f"{self.kind}{index + 1}@{self.span.line}"


@dataclass(frozen=True, slots=True)
class Setting:
    key: Name
    value: Quantity | Name | Action
    span: Span


@dataclass(frozen=True, slots=True)
class AgentDecl:
    kind: str  # "shape", "parameter", "signed", "sensor"
    name: Name
    doc: str | None
    settings: tuple[Setting, ...]
    rules: tuple[Rule, ...]
    span: Span


Item = Use | Logic | FeatureDecl | ParameterDecl | AgentDecl


@dataclass(frozen=True, slots=True)
class RuleFile:
    path: Path
    text: str
    items: tuple[Item, ...] = field(default=())

    def of_type(self, kind: type) -> list:
        return [item for item in self.items if isinstance(item, kind)]


def walk_tests(condition: Condition):
    """Every `Test` leaf of a condition, left to right."""
    if isinstance(condition, Test):
        yield condition
    elif isinstance(condition, Not):
        yield from walk_tests(condition.operand)
    else:
        for operand in condition.operands:
            yield from walk_tests(operand)
