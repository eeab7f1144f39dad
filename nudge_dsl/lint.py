"""Warnings about a checked program: gaps, dead rules and dead definitions.

These need values, not just names, so they run on the checked `Program`. A rule that can never
fire is found numerically: its condition is evaluated by the compiled numpy path on a grid
built from every breakpoint of the sets it reads (plus the midpoints between them, where a
piecewise-linear membership takes its interior values), and on every crisp value.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np

from . import ast
from .compiler import condition_function
from .diagnostics import Diagnostic
from .model import Agent, Feature, Program

GRID_LIMIT = 200_000  # larger products are sampled (seeded) rather than enumerated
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
    ordered = sorted(points)
    mids = [(a + b) / 2.0 for a, b in itertools.pairwise(ordered)]
    return np.array(sorted(ordered + mids))


def _dead_rules(agent: Agent, features: dict[str, Feature]) -> list[Diagnostic]:
    out = []
    rng = np.random.default_rng(0)
    for rule in agent.rules:
        names = list(dict.fromkeys(t.feature.text for t in ast.walk_tests(rule.condition)))
        grids = [_grid(features[name]) for name in names]
        size = int(np.prod([len(g) for g in grids]))
        if size <= GRID_LIMIT:
            mesh = np.meshgrid(*grids, indexing="ij")
            batch = {n: m.ravel() for n, m in zip(names, mesh, strict=True)}
        else:
            batch = {n: rng.choice(g, GRID_LIMIT) for n, g in zip(names, grids, strict=True)}
        peak = float(np.max(condition_function(rule.condition, features, agent.logic)(batch)))
        if peak <= 1e-12:
            out.append(_never_fires(rule, names, _clash(rule.condition, batch, features,
                                                        agent.logic)))
        elif rule.reflex is not None and peak < agent.reflex_level:
            out.append(Diagnostic("W202", f"reflex '{rule.label}' can never fire: its condition "
                                  f"peaks at {peak:.2f}, below the reflex level "
                                  f"{agent.reflex_level:g}", rule.decl.span))
    return out


def _clash(condition: ast.Condition, batch: dict, features: dict[str, Feature],
           logic: str) -> list[ast.Condition]:
    """The fewest conjuncts of a dead condition that are still 0 together on the batch that
    showed it dead: the tests that clash. Each conjunct left out in turn is dropped when the
    rest stays 0 (no new sampling: the same points)."""
    parts = list(condition.operands) if isinstance(condition, ast.And) else [condition]
    if len(parts) == 1:
        return parts

    def dead(subset: list[ast.Condition]) -> bool:
        sub = subset[0] if len(subset) == 1 else ast.And(tuple(subset), condition.span)
        return float(np.max(condition_function(sub, features, logic)(batch))) <= 1e-12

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
