"""The nudge rule language: grammar, parser, AST, units, fuzzy sets, checker, compiler, linter.

Typical use::

    from nudge.dsl import load_program, compile_program
    network = compile_program(load_program(["rules/"]))
    network.agents["rectangle"].evaluate_one({"radial_angle": 0.1, ...})

This layer knows nothing about robots: features, parameters and agents are names and numbers.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from .checker import check
from .compiler import CompiledAgent, CompiledNetwork, Evaluation, OneEvaluation, compile_program
from .diagnostics import CODES, Diagnostic, NudgeError, RuleCheckError, RuleSyntaxError, Severity
from .lint import lint
from .loader import expand, load
from .model import Agent, CheckedRule, Feature, FuzzySet, Parameter, Program

__all__ = [
    "CODES", "Agent", "CheckResult", "CheckedRule", "CompiledAgent", "CompiledNetwork",
    "Diagnostic", "Evaluation", "Feature", "FuzzySet", "NudgeError", "OneEvaluation",
    "Parameter", "Program", "RuleCheckError", "RuleSyntaxError", "Severity", "check_paths",
    "compile_program", "load_program",
]


@dataclass(frozen=True, slots=True)
class CheckResult:
    program: Program | None  # None when there is any error
    diagnostics: list[Diagnostic]
    sources: dict[Path, str]  # file text by path, to draw carets

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.severity is Severity.ERROR]

    @property
    def warnings(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.severity is Severity.WARNING]


def check_paths(paths: Iterable[str | Path], *, warnings: bool = True) -> CheckResult:
    """Load, check and lint; never raises for what a file contains (only for missing paths).

    `warnings=False` skips the linter's numeric checks, which loading for a run does not need.
    """
    paths = [Path(p) for p in paths]
    loaded = load(paths)
    program, diagnostics = check(loaded)
    if program is not None and warnings:
        targets = {path.resolve() for path in expand(paths)}
        diagnostics = sorted(diagnostics + lint(program, targets), key=Diagnostic.sort_key)
    return CheckResult(program, diagnostics, loaded.sources)


def load_program(paths: Iterable[str | Path]) -> Program:
    """A checked program, or `RuleCheckError` carrying every error (warnings are allowed)."""
    result = check_paths(paths, warnings=False)
    if result.program is None:
        raise RuleCheckError(result.errors, result.sources)
    return result.program
