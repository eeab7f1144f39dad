"""Warnings about a checked program: gaps, dead rules and dead definitions.

These need values, not just names, so they run on the checked `Program`. Whether a rule can
ever fire (W202) is decided, not sampled: every membership is linear (a gaussian monotone)
between the grid points of `_grid`, so each test's class (0, between, 1) is constant there,
the class of a condition follows from its tests' classes, and a feature tested only once can
take any of its classes independently of the rest. Only features tested more than once are
enumerated, within `SAMPLE_BUDGET` combinations; past that nothing is claimed. So the cost
does not grow with the number of features a rule reads, and W202 is never said falsely.
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np

from . import ast
from .diagnostics import Diagnostic
from .fuzzy import HEDGES
from .model import Agent, Feature, Program

# Most combinations the W202 check enumerates for one rule (of the sample points of the
# features it tests more than once); beyond that it claims nothing. See `_can_fire`.
SAMPLE_BUDGET = 200_000
COVERAGE_SAMPLES = 2001


def lint(program: Program, targets: set[Path] | None = None) -> list[Diagnostic]:
    """Warnings about the definitions in `targets` (resolved paths; all files when None).

    Files that were only pulled in by `use` are not linted: checking one agent file should
    speak of that file, not of every set of the shared library it uses.
    """
    resolved: dict[Path, Path] = {}

    def wanted(span) -> bool:  # only the definitions of the files asked about
        if targets is None:
            return True
        if span.path not in resolved:
            resolved[span.path] = span.path.resolve()
        return resolved[span.path] in targets

    out: list[Diagnostic] = []
    for feature in program.features.values():
        if wanted(feature.decl.span):
            out.extend(_coverage(feature))
    for agent in program.agents.values():
        if wanted(agent.decl.span):
            out.extend(_dead_rules(agent, program.features))
    if program.agents:
        out.extend(d for d in _unused(program) if wanted(d.span))
    return out


def _coverage(feature: Feature) -> list[Diagnostic]:
    if feature.categorical or not feature.sets:
        return []
    lo, hi = feature.domain
    xs = np.linspace(lo, hi, COVERAGE_SAMPLES)
    covered = np.zeros_like(xs)
    for fuzzy_set in feature.sets.values():
        covered = np.maximum(covered, fuzzy_set.membership(xs))
    # runs of uncovered samples: each from its first sample to the next covered one
    empty = np.concatenate([[False], covered <= 0.0, [False]])
    edges = np.flatnonzero(np.diff(empty.astype(np.int8)))
    gaps = [(float(xs[a]), float(xs[b]) if b < len(xs) else hi)
            for a, b in zip(edges[::2], edges[1::2], strict=True)]
    step = (hi - lo) / (COVERAGE_SAMPLES - 1)
    gaps = [(a, b) for a, b in gaps if b - a > 2.0 * step]
    # Snap the sampled ends to the set breakpoints they stand for.
    marks = [lo, hi] + [p for s in feature.sets.values() for p in s.membership.breakpoints]
    gaps = [(_snap(a, marks, step), _snap(b, marks, step)) for a, b in gaps]
    if not gaps:
        return []
    scale = _display_scale(feature)
    unit = f" {feature.unit}" if feature.unit else ""
    said = ", ".join(f"{a / scale:.4g}..{b / scale:.4g}{unit}" for a, b in gaps[:3])
    return [Diagnostic("W201", f"no set of '{feature.name}' covers {said}",
                       feature.decl.name.span)]


def _snap(x: float, marks: list[float], step: float) -> float:
    near = min(marks, key=lambda m: abs(m - x))
    return near if abs(near - x) <= step * 1.5 else x


def _display_scale(feature: Feature) -> float:
    from .units import parse_unit

    return parse_unit(feature.unit).scale


def _grid(feature: Feature) -> np.ndarray:
    """Every place a membership of `feature` can change slope or jump, and the midpoints
    between them: on each open stretch between two such places every membership is linear
    (or, for a gaussian, monotone), so these points see everything the sets can do."""
    if feature.categorical:
        return np.array(feature.values)
    lo, hi = feature.domain
    points = {lo, hi}
    for fuzzy_set in feature.sets.values():
        for p in fuzzy_set.membership.breakpoints:
            if feature.period is not None:
                p = lo + (p - lo) % feature.period
            if lo <= p <= hi:
                points.add(p)
        if feature.period is not None:
            # Half a turn from its centre a set's wrapped membership jumps: sample the seam
            # and a hair before it, so that both sides' values are seen.
            seam = lo + (fuzzy_set.membership.centre + feature.period / 2.0 - lo) % feature.period
            hair = feature.period * 1e-9
            points.update((seam, seam - hair if seam > lo else hi - hair))
    ordered = sorted(points)
    mids = [(a + b) / 2.0 for a, b in itertools.pairwise(ordered)]
    return np.array(sorted(ordered + mids))


# Three truth classes of a membership value: 0, strictly between, 1; a set of them is a mask.
_ZERO, _SOME, _ONE = 1, 2, 4
_TOLERANCE = 1e-9  # rounding in the formulas: (b - a) * (1 / (b - a)) need not be exactly 1


def _mask_table(rank_op) -> np.ndarray:
    """How a binary operator acts on masks, from how it acts on the classes (ranked 0, 1, 2).

    Both logics agree on classes: min and the product are 0 when either side is, 1 when both
    are; max and the probabilistic sum are 1 when either side is, 0 when both are."""
    table = np.zeros((8, 8), dtype=np.uint8)
    for a in range(8):
        for b in range(8):
            for i in range(3):
                for j in range(3):
                    if a >> i & 1 and b >> j & 1:
                        table[a, b] |= 1 << rank_op(i, j)
    return table


_AND = _mask_table(min)
_OR = _mask_table(max)
_NOT = np.array([sum(1 << (2 - i) for i in range(3) if m >> i & 1) for m in range(8)],
                dtype=np.uint8)


def _classes(values: np.ndarray) -> np.ndarray:
    """The class bit of every membership value."""
    return np.where(values <= _TOLERANCE, _ZERO,
                    np.where(values >= 1.0 - _TOLERANCE, _ONE, _SOME)).astype(np.uint8)


class _RuleSpace:
    """The values every test of one rule takes at the sample points of its feature.

    A feature tested once varies independently of every other test, so only the features
    tested more than once (`shared`) are enumerated; the others enter as everything their one
    test can be. This keeps the work independent of how many features a rule reads."""

    def __init__(self, condition: ast.Condition, features: dict[str, Feature]):
        self.tests = list(ast.walk_tests(condition))
        self.names = list(dict.fromkeys(t.feature.text for t in self.tests))
        grids = {name: _grid(features[name]) for name in self.names}
        self.values: dict[int, np.ndarray] = {}  # id(test) -> its value at each grid point
        for test in self.tests:
            self.values[id(test)] = _test_values(test, features[test.feature.text],
                                                 grids[test.feature.text])
        counts: dict[str, int] = {}
        for test in self.tests:
            counts[test.feature.text] = counts.get(test.feature.text, 0) + 1
        self.shared = [name for name in self.names if counts[name] > 1]
        self.categorical = {name: features[name].categorical for name in self.names}

    def of(self, name: str) -> list[ast.Test]:
        return [t for t in self.tests if t.feature.text == name]


def _test_values(test: ast.Test, feature: Feature, grid: np.ndarray) -> np.ndarray:
    """What the compiled condition computes for this one test at each grid point."""
    if feature.categorical:
        mu = (grid == test.set.text).astype(float)
    else:
        mu = np.asarray(feature.sets[test.set.text].membership(grid), dtype=float)
        for hedge in test.hedges:
            mu = mu ** HEDGES[hedge.text]
    return 1.0 - mu if test.negated else mu


def _combinations(counts: list[int]) -> np.ndarray | None:
    """Every combination of one index per axis, as rows; None when more than the budget."""
    if math.prod(counts) > SAMPLE_BUDGET:
        return None
    if not counts:
        return np.zeros((1, 0), dtype=np.intp)
    mesh = np.meshgrid(*[np.arange(n) for n in counts], indexing="ij")
    return np.stack([m.ravel() for m in mesh], axis=1)


def _can_fire(condition: ast.Condition, space: _RuleSpace) -> bool | None:
    """Whether the condition is above 0 for some values of its features; None when that
    cannot be decided within the budget (then nothing is claimed).

    Exact, not sampled: whether a condition is 0, 1 or in between follows from the same of
    each test (for either logic), each test's class is constant between grid points, and the
    shared features are enumerated over every distinct combination of their tests' classes."""
    leaves: dict[int, np.ndarray] = {}
    axes: list[tuple[str, np.ndarray]] = []  # shared feature -> its distinct class rows
    for name in space.shared:
        tests = space.of(name)
        rows = np.stack([_classes(space.values[id(t)]) for t in tests], axis=1)
        axes.append((name, np.unique(rows, axis=0)))
    combos = _combinations([len(rows) for _, rows in axes])
    if combos is None:
        return None
    for column, (name, rows) in enumerate(axes):
        for k, test in enumerate(space.of(name)):
            leaves[id(test)] = rows[combos[:, column], k]
    for test in space.tests:
        if id(test) not in leaves:  # tested once: any class its values take
            leaves[id(test)] = np.bitwise_or.reduce(_classes(space.values[id(test)]))
    mask = _mask(condition, leaves)
    return bool(np.any(np.asarray(mask) & (_SOME | _ONE)))


def _mask(node: ast.Condition, leaves: dict[int, np.ndarray]):
    if isinstance(node, ast.Test):
        return leaves[id(node)]
    if isinstance(node, ast.Not):
        return _NOT[_mask(node.operand, leaves)]
    table = _AND if isinstance(node, ast.And) else _OR
    result = _mask(node.operands[0], leaves)
    for operand in node.operands[1:]:
        result = table[result, _mask(operand, leaves)]
    return result


def _peak_bound(condition: ast.Condition, space: _RuleSpace, logic: str) -> float | None:
    """An upper bound of the condition over all feature values (exact when no feature is
    tested twice); None when it cannot be had within the budget.

    Interval arithmetic: between two neighbouring grid points every test is monotone, so its
    range there lies between its two end values; every operator is monotone in each operand.
    Features tested once contribute their whole range; shared ones are enumerated by stretch."""
    bounds: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    axes: list[str] = []
    for name in space.shared:
        axes.append(name)
    counts = []
    for name in axes:
        n = len(space.values[id(space.of(name)[0])])
        counts.append(n if space.categorical[name] else n - 1)
    combos = _combinations(counts)
    if combos is None:
        return None
    for column, name in enumerate(axes):
        index = combos[:, column]
        for test in space.of(name):
            v = space.values[id(test)]
            if space.categorical[name]:
                bounds[id(test)] = (v[index], v[index])
            else:
                a, b = v[index], v[index + 1]
                bounds[id(test)] = (np.minimum(a, b), np.maximum(a, b))
    for test in space.tests:
        if id(test) not in bounds:
            v = space.values[id(test)]
            bounds[id(test)] = (np.min(v), np.max(v))
    return float(np.max(_interval(condition, bounds, logic)[1]))


def _interval(node: ast.Condition, bounds, logic: str):
    if isinstance(node, ast.Test):
        return bounds[id(node)]
    if isinstance(node, ast.Not):
        lo, hi = _interval(node.operand, bounds, logic)
        return 1.0 - hi, 1.0 - lo
    conjunction = isinstance(node, ast.And)
    lo, hi = _interval(node.operands[0], bounds, logic)
    for operand in node.operands[1:]:
        lo2, hi2 = _interval(operand, bounds, logic)
        if logic == "min_max":
            fold = np.minimum if conjunction else np.maximum
            lo, hi = fold(lo, lo2), fold(hi, hi2)
        elif conjunction:
            lo, hi = lo * lo2, hi * hi2
        else:
            lo, hi = lo + lo2 - lo * lo2, hi + hi2 - hi * hi2
    return lo, hi


def _dead_rules(agent: Agent, features: dict[str, Feature]) -> list[Diagnostic]:
    """W202 only when it is proved: a rule that may fire, or that cannot be decided within
    the budget, is never reported."""
    out = []
    for rule in agent.rules:
        space = _RuleSpace(rule.condition, features)
        fires = _can_fire(rule.condition, space)
        if fires is False:
            out.append(_never_fires(rule, space.names, _clash(rule.condition, features)))
        elif fires and rule.reflex is not None:
            peak = _peak_bound(rule.condition, space, agent.logic)
            if peak is not None and peak < agent.reflex_level - _TOLERANCE:
                out.append(Diagnostic("W202", f"reflex '{rule.label}' can never fire: its "
                                      f"condition is at most {peak:.2f}, below the reflex "
                                      f"level {agent.reflex_level:g}", rule.decl.span))
    return out


def _clash(condition: ast.Condition, features: dict[str, Feature]) -> list[ast.Condition]:
    """The fewest conjuncts of a dead condition that are still dead together: the tests
    that clash. Each conjunct is dropped in turn when the rest stays provably dead."""
    parts = list(condition.operands) if isinstance(condition, ast.And) else [condition]
    if len(parts) == 1:
        return parts

    def dead(subset: list[ast.Condition]) -> bool:
        sub = subset[0] if len(subset) == 1 else ast.And.of(tuple(subset), condition.span)
        return _can_fire(sub, _RuleSpace(sub, features)) is False

    kept = list(parts)
    for part in parts:
        rest = [p for p in kept if p is not part]
        if rest and dead(rest):
            kept = rest
    return kept


def _said(condition: ast.Condition) -> str:
    """A condition as it could be written (hedges and `not` included)."""
    if isinstance(condition, ast.Test):
        words = [condition.feature.text, "is", *(["not"] if condition.negated else []),
                 *(h.text for h in condition.hedges), condition.set.text]
        return " ".join(words)
    if isinstance(condition, ast.Not):
        return f"not {_said(condition.operand)}"
    joiner = " and " if isinstance(condition, ast.And) else " or "
    return "(" + joiner.join(_said(c) for c in condition.operands) + ")"


def _never_fires(rule, names: list[str], clash: list[ast.Condition]) -> Diagnostic:
    """W202 at the first of the tests that clash, with the others as notes."""
    from .diagnostics import Note

    quoted = [f"'{_said(c)}'" for c in clash]
    if len(clash) == 1:
        why = f"{quoted[0]} is never true"
    else:
        why = ", ".join(quoted[:-1]) + f" and {quoted[-1]} are never true together"
    notes = tuple(Note(f"'{_said(c)}' is here", c.span) for c in clash[1:])
    return Diagnostic(
        "W202", f"{rule.kind} '{rule.label}' can never fire: its condition is 0 for every value "
        f"of {', '.join(names)}; {why}", clash[0].span,
        help="remove one of them, or test another set" if len(clash) > 1 else
        "test a set that can be true here", notes=notes)


def _unused(program: Program) -> list[Diagnostic]:
    used_sets: set[tuple[str, str]] = set()
    used_features: set[str] = set()
    used_parameters: set[str] = set()
    for agent in program.agents.values():
        if agent.parameter:
            used_parameters.add(agent.parameter)
        for rule in agent.rules:
            used_features.update(rule.features)
            if rule.reflex is not None:
                used_parameters.add(rule.reflex.parameter)
            for test in ast.walk_tests(rule.condition):
                used_sets.add((test.feature.text, test.set.text))
    for feature in list(program.features.values()):
        if feature.name in used_features and feature.rate_of:
            used_features.add(feature.rate_of)
        if feature.name in used_features and feature.previous_of:
            used_features.add(feature.previous_of)  # `X against previous` reads X
    out = []
    for feature in program.features.values():
        if feature.name not in used_features:
            out.append(Diagnostic("W204", f"feature '{feature.name}' is read by no rule",
                                  feature.decl.name.span))
            continue
        for fuzzy_set in feature.sets.values():
            if (feature.name, fuzzy_set.name) not in used_sets:
                out.append(Diagnostic("W203", f"set '{fuzzy_set.name}' of '{feature.name}' is "
                                      f"used by no rule", fuzzy_set.decl.name.span))
    for parameter in program.parameters.values():
        if parameter.name not in used_parameters:
            out.append(Diagnostic("W205", f"parameter '{parameter.name}' is changed by no agent",
                                  parameter.decl.name.span))
    return out
