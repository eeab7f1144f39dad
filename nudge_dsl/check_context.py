"""What the checker's passes share: the `Context` (diagnostics so far, definitions by name)
and the wording of numbers, ranges and notes in messages.

Kept apart from `checker` so that the passes (`check_agents`, `check_families`) import it,
and `checker` imports them, with no import going back up.
"""

from __future__ import annotations

import re
from collections import Counter
from pathlib import Path

from . import ast
from .diagnostics import Diagnostic, Edit, Fix, Note
from .loader import Loaded
from .model import Program, Tunable
from .units import DIMENSIONLESS, Dimension, describe, example_unit, parse_unit

_DID_YOU_MEAN = re.compile(r"did you mean '([A-Za-z_]\w*)'\?")


class Context:
    """What both passes share: the diagnostics so far and the definitions by name."""

    def __init__(self, loaded: Loaded):
        self.loaded = loaded
        self.diagnostics: list[Diagnostic] = list(loaded.diagnostics)
        self.program = Program(files=tuple(loaded.files))
        self.origin: dict[str, Path] = {}  # definition name -> resolved file it lives in
        self.family_origin: dict[str, Path] = {}  # families have a namespace of their own
        self.untunable: set[ast.Span] = set()  # numbers whose `tune` is E123 (see `_untunable`)
        self._tune_si: dict[ast.Span, tuple[float, float]] = {}  # checked ranges, in SI
        # features declared but invalid (a bad domain): rules that read them say nothing more
        self.broken: set[str] = set()
        self.program_decls: dict[str, ast.FeatureDecl] = {}  # feature name -> declaration
        self._units: dict[Path, Counter] = {}

    def error(self, code: str, message: str, span: ast.Span, *, help: str | None = None,
              notes: tuple[Note, ...] = (), fix: Fix | None = None) -> None:
        if fix is None and help is None:
            help, fix = self._rename(message, span)
        self.diagnostics.append(Diagnostic(code, message, span, help, notes, fix))

    def _rename(self, message: str, span: ast.Span) -> tuple[str | None, Fix | None]:
        """A did-you-mean with one candidate, about the very word under the span, is a
        certain fix: replace the word."""
        match = _DID_YOU_MEAN.search(message)
        if match is None or message.startswith("shape agent") or span.line != span.end_line:
            return None, None
        word = self.text_at(span)
        if not word or f"'{word}'" not in message[:match.start()]:
            return None, None
        candidate = match.group(1)
        if candidate == word:  # the name exists but this file cannot see it
            return None, None
        return (f"replace '{word}' with '{candidate}'",
                Fix(f"replace '{word}' with '{candidate}'", (Edit(span, candidate),)))

    def text_at(self, span: ast.Span) -> str | None:
        """The source text of a one-line span."""
        source = self.loaded.sources.get(span.path)
        if source is None:
            return None
        lines = source.splitlines()
        if not 1 <= span.line <= len(lines):
            return None
        return lines[span.line - 1][span.column - 1:span.end_column - 1]

    def file_unit(self, path: Path, dimension: Dimension) -> tuple[str | None, bool]:
        """The unit this file writes most for `dimension`, and whether it is the only one."""
        if path not in self._units:
            counts: Counter = Counter()
            for rule_file in self.loaded.files:
                if rule_file.path == path:
                    for quantity in ast.quantities(rule_file.items):
                        if quantity.unit is not None:
                            counts[quantity.unit] += 1
            self._units[path] = counts
        found = [(n, u) for u, n in self._units[path].items()
                 if parse_unit(u).dimension == dimension]
        if not found:
            return None, False
        return max(found)[1], len(found) == 1

    def si(self, quantity: ast.Quantity, dimension: Dimension, what: str, *,
           unit: str | None = None, notes: tuple[Note, ...] = (),
           certain: bool | None = None) -> float | None:
        """The SI value of a quantity that must have `dimension`, else a diagnostic.
        `unit`: the unit this place is written in (a feature's, a parameter's), for the fix;
        `certain`: whether adding that unit is sure to mean what was meant (default: when
        `unit` is given)."""
        written_unit = parse_unit(quantity.unit)
        if written_unit.dimension != dimension:
            if quantity.unit is None and self.loaded.unit_was_unknown(quantity.span):
                return None  # an unknown unit, reported where it is written
            self._mismatch(quantity, dimension, what, unit, notes, certain)
            return None
        unit = written_unit
        if quantity.tune is not None and quantity.number not in self.untunable:
            self._tune_range(quantity, what)
        return quantity.value * unit.scale

    def _mismatch(self, quantity: ast.Quantity, dimension: Dimension, what: str,
                  unit: str | None, notes: tuple[Note, ...],
                  certain: bool | None = None) -> None:
        """E106 with the unit to write: the place's own, else the one the file uses."""
        number = number_text(quantity.value)
        written = f"{number} {quantity.unit}" if quantity.unit else number
        have = parse_unit(quantity.unit).dimension
        certain = unit is not None if certain is None else certain
        if unit is None:
            unit, certain = self.file_unit(quantity.span.path, dimension)
        unit = unit or example_unit(dimension)
        help, fix = None, None
        if dimension == DIMENSIONLESS:
            hint = " (write it without a unit)"
            help = f"write '{number_text(quantity.value)}' without a unit"
            fix = Fix(help, (Edit(quantity.span, number_text(quantity.value)),), safe=False)
        elif quantity.unit is None:
            hint = f" (write it in {unit})"
            help = f"write '{written} {unit}'"
            end = quantity.span
            at = ast.Span.at(end.path, end.end_line, end.end_column, end.end_line, end.end_column)
            fix = Fix(f"add the unit '{unit}'", (Edit(at, f" {unit}"),), safe=certain)
        else:
            hint = f" (write it in {unit})"
            help = f"{what} takes {with_article(describe(dimension))}, such as '{number} {unit}'"
        self.error("E106", f"{what} is {with_article(describe(dimension))}, but '{written}' is "
                   f"{with_article(describe(have))}{hint}", quantity.span, help=help, notes=notes,
                   fix=fix)

    def _tune_range(self, quantity: ast.Quantity, what: str) -> None:
        """Both ends of a `tune [low, high]` in the number's dimension, low below high, and
        the number itself inside: a range checked here waits for `tunable`."""
        tune, unit = quantity.tune, parse_unit(quantity.unit)
        ends = []
        for bound, symbol, span, end in ((tune.low, tune.low_unit, tune.low_span, "low"),
                                         (tune.high, tune.high_unit, tune.high_span, "high")):
            bound_unit = parse_unit(symbol if symbol is not None else quantity.unit)
            if bound_unit.dimension != unit.dimension:
                self.error("E106", f"the {end} end of the tune range of {what} is "
                           f"{with_article(describe(bound_unit.dimension))}, but the number is "
                           f"{with_article(describe(unit.dimension))}", span)
                return
            ends.append(bound * bound_unit.scale)
        low, high = ends
        shown = _written(low / unit.scale, high / unit.scale, quantity.unit)
        if not low < high:
            self.error("E122", f"a tune range runs from low to high, but {shown} does not",
                       tune.span)
        elif not low <= quantity.value * unit.scale <= high:
            self.error("E122", f"{what} is {number_text(quantity.value)}"
                       f"{' ' + quantity.unit if quantity.unit else ''}, outside its tune "
                       f"range {shown}", quantity.span)
        else:
            self._tune_si[quantity.number] = (low, high)

    def tune_range_si(self, quantity: ast.Quantity) -> tuple[float, float] | None:
        """The checked tune range of a number, in SI; None when it has none (or a bad one)."""
        return self._tune_si.get(quantity.number) if quantity.tune is not None else None

    def tunable(self, quantity: ast.Quantity, label: str, allowed, rule: str) -> None:
        """Register a tunable number whose whole range the place allows: `allowed(x)` says
        whether the SI value x may stand here, `rule` says in words what may."""
        ends = self.tune_range_si(quantity)
        if ends is None:
            return
        unit = parse_unit(quantity.unit)
        bad = False
        for end, span in zip(ends, (quantity.tune.low_span, quantity.tune.high_span),
                             strict=True):
            if not allowed(end):
                bad = True
                self.error("E122", f"the tune range of '{label}' reaches "
                           f"{number_text(end / unit.scale)}"
                           f"{' ' + quantity.unit if quantity.unit else ''}, but {rule}", span)
        if not bad:
            self.program.tunables.append(
                Tunable(label, quantity, ends[0] / unit.scale, ends[1] / unit.scale))

    def visible(self, name: str, span: ast.Span) -> bool:
        """Whether the file at `span` can see the definition called `name`."""
        origin = self.origin.get(name)
        return origin is not None and origin in self.loaded.scope(span.path)


def with_article(word: str) -> str:
    """'a length', 'an angle', 'a plain number': a dimension's name as a message says it."""
    if word == "dimensionless":
        return "a plain number"
    return ("an " if word[:1] in "aeiou" else "a ") + word


def number_text(value: float) -> str:
    """A number as a file would write it: shortest general form."""
    return f"{value:g}"


def _written(low: float, high: float, unit: str | None) -> str:
    return f"[{number_text(low)}, {number_text(high)}]" + (f" {unit}" if unit else "")


def written_range(lo_si: float, hi_si: float, unit: str | None) -> str:
    """A domain as the file writes one: '[0 deg, 45 deg]'."""
    return f"[{shown(lo_si, unit)}, {shown(hi_si, unit)}]"


def defined_at(what: str, span: ast.Span) -> Note:
    return Note(f"{what} is defined here", span)


def shown(value_si: float, unit: str | None) -> str:
    """An SI value in the unit the file writes: '0.3 m' in cm is '30 cm'."""
    scale = parse_unit(unit).scale
    return f"{value_si / scale:.4g}" + (f" {unit}" if unit else "")
