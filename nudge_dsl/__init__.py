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
from .compiler import CompiledAgent, CompiledNetwork, compile_program
from .diagnostics import (
    CODES,
    Diagnostic,
    NudgeError,
    RuleCheckError,
    RuleSyntaxError,
    Severity,
    point_span,
)
from .evaluation import Evaluation, OneEvaluation
from .gc_pause import gc_paused
from .impulse import NetworkImpulse
from .inputs import Provided
from .lint import lint
from .loader import expand, load
from .model import Agent, CheckedRule, Feature, FuzzySet, Parameter, Program

__all__ = [
    "CODES", "Agent", "CheckResult", "CheckedRule", "CompiledAgent", "CompiledNetwork",
    "Diagnostic", "Evaluation", "Feature", "FuzzySet", "NetworkImpulse", "NudgeError",
    "OneEvaluation",
    "Parameter", "Program", "Provided", "RuleCheckError", "RuleSyntaxError", "Severity",
    "check_paths",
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


def check_paths(paths: Iterable[str | Path], *, warnings: bool = True,
                roots: Iterable[Path] = (), provided: Provided | None = None,
                overlay: dict[Path, str] | None = None) -> CheckResult:
    """Load, check and lint; never raises for what a file contains (only for missing paths).

    `warnings=False` skips the linter's numeric checks, which loading for a run does not need.
    `roots`: folders besides the given paths' own that `use` may reach into.
    `provided`: what the runtime writes for rules (else features nothing provides are not
    sought). `overlay`: text by absolute path that stands for a file (an editor's buffer).
    """
    with gc_paused():
        return _check_paths([Path(p) for p in paths], warnings, roots, provided, overlay)


def _check_paths(paths: list[Path], warnings: bool, roots: Iterable[Path],
                 provided: Provided | None, overlay: dict[Path, str] | None) -> CheckResult:
    loaded = load(paths, roots=roots, overlay=overlay)
    if not loaded.sources and not loaded.diagnostics:  # an empty folder: nothing at all
        where = paths[0] if paths else Path(".")
        return CheckResult(None, [Diagnostic(
            "E125", "no rule files (*.nudge) here: nothing would run", point_span(where, 1, 1))],
            loaded.sources)
    try:
        program, diagnostics = check(loaded, provided)
        if program is not None and warnings:
            targets = {path.resolve() for path in expand(paths, overlay)}
            diagnostics = sorted(diagnostics + lint(program, targets), key=Diagnostic.sort_key)
    except RecursionError:  # a structure too deep for the checker's walks
        where = loaded.files[0].path if loaded.files else paths[0]
        return CheckResult(None, [Diagnostic(
            "E004", "nested too deeply to check", point_span(where, 1, 1))], loaded.sources)
    return CheckResult(program, diagnostics, loaded.sources)


def load_program(paths: Iterable[str | Path], *, roots: Iterable[Path] = ()) -> Program:
    """A checked program, or `RuleCheckError` carrying every error (warnings are allowed).
    `roots` as for `check_paths`."""
    with gc_paused(freeze_large=True):  # a run's program: kept for as long as the run
        result = check_paths(paths, warnings=False, roots=roots)
    if result.program is None:
        raise RuleCheckError(result.errors, result.sources)
    return result.program
