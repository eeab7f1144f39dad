"""The checked program: features, parameters and agents with every value in SI units.

The checker builds this from the syntax tree once all names resolve and all values are valid;
the compiler, the runtime and the explanations read only this. Each object keeps its `decl`
(the syntax node) so that anything said about it can point at the source.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from . import ast
from .families import Family
from .fuzzy import Membership
from .units import Dimension


@dataclass(frozen=True, slots=True)
class FuzzySet:
    name: str
    membership: Membership
    decl: ast.SetDecl


@dataclass(frozen=True, slots=True)
class Feature:
    name: str
    doc: str | None
    dimension: Dimension | None  # None for categorical features
    unit: str | None  # the unit the author wrote the domain in, for display
    domain: tuple[float, float] | None
    circular: bool
    rate_of: str | None
    sets: dict[str, FuzzySet]
    values: tuple[str, ...]
    decl: ast.FeatureDecl
    # computed features: the compiled definition `f(params, geometry)`, and for
    # `X against previous` the feature X whose previous value it compares
    definition: Callable | None = None
    previous_of: str | None = None

    @property
    def computed(self) -> bool:
        return self.definition is not None

    @property
    def categorical(self) -> bool:
        return self.domain is None

    @property
    def period(self) -> float | None:
        if self.circular and self.domain is not None:
            return self.domain[1] - self.domain[0]
        return None


@dataclass(frozen=True, slots=True)
class Parameter:
    name: str
    doc: str | None
    dimension: Dimension
    unit: str | None
    bounds: tuple[float, float]
    decl: ast.ParameterDecl
    default: float | None = None

    @property
    def default_value(self) -> float:
        """The declared default, else the middle of the range."""
        return self.default if self.default is not None else sum(self.bounds) / 2


@dataclass(frozen=True, slots=True)
class Workspace:
    """Where in the path plane (relative to the path's centre) every family must stay [m]."""

    x: tuple[float, float]
    z: tuple[float, float]
    decl: ast.WorkspaceDecl


@dataclass(frozen=True, slots=True)
class Reflex:
    """A reflex's change: `by` (SI), scaled by `feature / per` when `per_feature` is set."""

    parameter: str
    by: float
    per: float | None
    per_feature: str | None
    at_most: float | None


@dataclass(frozen=True, slots=True)
class CheckedRule:
    label: str
    kind: str  # "rule" or "reflex"
    condition: ast.Condition
    verb: str  # excite, inhibit, dampen, level, change
    amount: float  # confidence amount or level; 0 for reflexes
    weight: float
    reflex: Reflex | None
    features: tuple[str, ...]  # every feature the condition (and scale) reads
    decl: ast.Rule


@dataclass(frozen=True, slots=True)
class Otherwise:
    """What an agent does with an impulse on which no rule fires."""

    verb: str  # "ignore", "excite", "inhibit", "dampen", "level"
    amount: float = 0.0


@dataclass(frozen=True, slots=True)
class Agent:
    kind: str  # "shape", "parameter", "signed", "sensor"
    name: str
    doc: str | None
    logic: str
    otherwise: Otherwise
    rules: tuple[CheckedRule, ...]
    decl: ast.AgentDecl
    half_life: float | None = None
    threshold: float | None = None
    floor: float | None = None
    votes_for: str | None = None
    parameter: str | None = None
    step: float | None = None
    publishes: str | None = None
    reflex_level: float = 0.5

    @property
    def rule_labels(self) -> tuple[str, ...]:
        return tuple(rule.label for rule in self.rules)

    @property
    def reads(self) -> tuple[str, ...]:
        """Every feature this agent's rules read, in first-use order."""
        seen: dict[str, None] = {}
        for rule in self.rules:
            for name in rule.features:
                seen.setdefault(name, None)
        return tuple(seen)


@dataclass(frozen=True, slots=True)
class Tunable:
    """A number marked `tune [low, high]`: its name, where it is written and its range, in
    the unit the number is written in (so that a tuned value is written back the same way)."""

    label: str  # "rectangle.corner_out.excite", "rectangle.half_life", "corner_distance.near.1"
    quantity: ast.Quantity
    low: float
    high: float

    @property
    def value(self) -> float:
        return self.quantity.value

    @property
    def unit(self) -> str | None:
        return self.quantity.unit


@dataclass(slots=True)
class Program:
    features: dict[str, Feature] = field(default_factory=dict)
    tunables: list[Tunable] = field(default_factory=list)  # in file order
    parameters: dict[str, Parameter] = field(default_factory=dict)
    agents: dict[str, Agent] = field(default_factory=dict)
    families: dict[str, Family] = field(default_factory=dict)
    workspace: Workspace | None = None
    files: tuple[ast.RuleFile, ...] = ()
