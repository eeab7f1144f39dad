"""Semantic checks of loaded rule files, and the checked `Program` they describe.

Checks run in two passes: first every definition (features with their sets, parameters,
agent names) is collected and validated, then every agent is checked against the definitions
its own file can see. Each problem is one `Diagnostic` with a stable code; the checker never
stops at the first one, so a user fixes a file in one go.
"""

from __future__ import annotations

import difflib
import math
import re
from collections import Counter
from pathlib import Path

from . import ast
from .diagnostics import Diagnostic, Edit, Fix, Note
from .fuzzy import LOGICS, SHAPES, canonical
from .loader import Loaded
from .model import Feature, FuzzySet, Parameter, Program, Tunable
from .units import DIMENSIONLESS, TIME, Dimension, describe, example_unit, parse_unit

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
        written = f"{_fmt(quantity.value)} {quantity.unit}" if quantity.unit else _fmt(
            quantity.value)
        have = parse_unit(quantity.unit).dimension
        certain = unit is not None if certain is None else certain
        if unit is None:
            unit, certain = self.file_unit(quantity.span.path, dimension)
        unit = unit or example_unit(dimension)
        help, fix = None, None
        if dimension == DIMENSIONLESS:
            hint = " (write it without a unit)"
            help = f"write '{_fmt(quantity.value)}' without a unit"
            fix = Fix(help, (Edit(quantity.span, _fmt(quantity.value)),), safe=False)
        elif quantity.unit is None:
            hint = f" (write it in {unit})"
            help = f"write '{written} {unit}'"
            end = quantity.span
            at = ast.Span.at(end.path, end.end_line, end.end_column, end.end_line, end.end_column)
            fix = Fix(f"add the unit '{unit}'", (Edit(at, f" {unit}"),), safe=certain)
        else:
            hint = f" (write it in {unit})"
            help = f"{what} takes {_a(describe(dimension))}, such as '{_fmt(quantity.value)} " \
                   f"{unit}'"
        self.error("E106", f"{what} is {_a(describe(dimension))}, but '{written}' is "
                   f"{_a(describe(have))}{hint}", quantity.span, help=help, notes=notes,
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
                           f"{_a(describe(bound_unit.dimension))}, but the number is "
                           f"{_a(describe(unit.dimension))}", span)
                return
            ends.append(bound * bound_unit.scale)
        low, high = ends
        shown = _written(low / unit.scale, high / unit.scale, quantity.unit)
        if not low < high:
            self.error("E122", f"a tune range runs from low to high, but {shown} does not",
                       tune.span)
        elif not low <= quantity.value * unit.scale <= high:
            self.error("E122", f"{what} is {_fmt(quantity.value)}"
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
                           f"{_fmt(end / unit.scale)}"
                           f"{' ' + quantity.unit if quantity.unit else ''}, but {rule}", span)
        if not bad:
            self.program.tunables.append(
                Tunable(label, quantity, ends[0] / unit.scale, ends[1] / unit.scale))

    def visible(self, name: str, span: ast.Span) -> bool:
        """Whether the file at `span` can see the definition called `name`."""
        origin = self.origin.get(name)
        return origin is not None and origin in self.loaded.scope(span.path)


def _a(word: str) -> str:
    if word == "dimensionless":
        return "a plain number"
    return ("an " if word[:1] in "aeiou" else "a ") + word


def _fmt(value: float) -> str:
    return f"{value:g}"


def _written(low: float, high: float, unit: str | None) -> str:
    return f"[{_fmt(low)}, {_fmt(high)}]" + (f" {unit}" if unit else "")


def _range(lo_si: float, hi_si: float, unit: str | None) -> str:
    """A domain as the file writes one: '[0 deg, 45 deg]'."""
    return f"[{shown(lo_si, unit)}, {shown(hi_si, unit)}]"


def suggest(word: str, choices) -> str:
    """'; did you mean ...?' with the one or two closest names (a fix only when one)."""
    close = difflib.get_close_matches(word, list(choices), n=2)
    if len(close) == 2 and difflib.SequenceMatcher(None, word, close[0]).ratio() > \
            difflib.SequenceMatcher(None, word, close[1]).ratio() + 0.1:
        close = close[:1]  # one clearly closer than the other
    if not close:
        return ""
    return "; did you mean " + " or ".join(f"'{c}'" for c in close) + "?"


def defined_at(what: str, span: ast.Span) -> Note:
    return Note(f"{what} is defined here", span)


def shown(value_si: float, unit: str | None) -> str:
    """An SI value in the unit the file writes: '0.3 m' in cm is '30 cm'."""
    scale = parse_unit(unit).scale
    return f"{value_si / scale:.4g}" + (f" {unit}" if unit else "")


def check(loaded: Loaded, provided=None) -> tuple[Program | None, list[Diagnostic]]:
    """Check loaded files; the program is returned only when there is no error.
    `provided` (an `inputs.Provided`): what the runtime writes, to find features nothing
    provides (E126); None skips that check."""
    from .check_agents import check_agents
    from .check_families import check_families
    from .inputs import check_inputs

    ctx = Context(loaded)
    _untunable(ctx)
    seen: dict[str, tuple[str, ast.Span]] = {}  # features and parameters: blackboard names
    agents: dict[str, tuple[str, ast.Span]] = {}
    for rule_file in loaded.files:
        for item in rule_file.items:
            if isinstance(item, ast.FeatureDecl):
                if _claim(ctx, seen, "feature", item.name, rule_file):
                    _feature(ctx, item, rule_file)
            elif isinstance(item, ast.ParameterDecl):
                if _claim(ctx, seen, "parameter", item.name, rule_file):
                    _parameter(ctx, item)
            elif isinstance(item, ast.AgentDecl):
                _claim(ctx, agents, "agent", item.name, rule_file, track=False)
            elif isinstance(item, ast.Logic):
                if item.name.text not in LOGICS:
                    ctx.error("E113", f"unknown logic '{item.name.text}'; valid: "
                              f"{', '.join(LOGICS)}", item.name.span)
    _rates(ctx)
    _keywords(ctx)
    check_families(ctx)
    check_agents(ctx)
    if provided is not None:
        check_inputs(ctx, provided)
    ctx.program.tunables.sort(key=lambda t: (str(t.quantity.span.path), t.quantity.span.line,
                                             t.quantity.span.column))
    ctx.diagnostics.sort(key=Diagnostic.sort_key)
    errors = [d for d in ctx.diagnostics if d.code.startswith("E")]
    return (None if errors else ctx.program), ctx.diagnostics


def _untunable(ctx: Context) -> None:
    """`tune` is for the numbers that weigh evidence: agent settings, rule amounts and
    weights, reflex changes and fuzzy-set values. Domains, defaults, families and the
    workspace say what the world is; a tuner has no business moving them."""
    for rule_file in ctx.loaded.files:
        for item in rule_file.items:
            if isinstance(item, ast.FeatureDecl):
                places = (item.domain, item.definition)
            elif isinstance(item, ast.ParameterDecl | ast.FamilyDecl | ast.WorkspaceDecl):
                places = (item,)
            else:
                continue
            for quantity in ast.quantities(places):
                if quantity.tune is not None:
                    ctx.untunable.add(quantity.number)
                    ctx.error("E123", "only agent settings, rule amounts and weights, reflex "
                              "changes and fuzzy-set values can be tuned; this number says "
                              "what the world is, not how to weigh evidence", quantity.tune.span)


# Words that the parser reads as keywords exactly where a name would be referred to: after
# `is` (hedges and `not`) and where a condition starts (`not`). Other keywords are fine names.
_UNREFERABLE = {"set": {"not", "very", "somewhat"}, "value": {"not", "very", "somewhat"},
                "feature": {"not"}}
_GEOMETRY_WORDS = {"distance", "angle", "length", "nearest"}  # where an expression's term starts


def _keywords(ctx: Context) -> None:
    """A name that parses where it is declared but can never be referred to is an error."""
    for rule_file in ctx.loaded.files:
        for item in rule_file.items:
            if isinstance(item, ast.ParameterDecl) and item.name.text in _GEOMETRY_WORDS:
                ctx.error("E116", f"'{item.name.text}' starts a geometric primitive in an "
                          "expression, so this parameter could never be used in a family or a "
                          "computed feature; rename it", item.name.span)
            elif isinstance(item, ast.FamilyDecl) and item.name.text == "path":
                ctx.error("E116", "'path' means the path traced now wherever a computed feature "
                          "names a family, so this family could never be measured; rename it",
                          item.name.span)
            if not isinstance(item, ast.FeatureDecl):
                continue
            names = [("feature", item.name)] + [("set", d.name) for d in item.sets] + [
                ("value", v) for v in item.values]
            for what, name in names:
                if name.text in _UNREFERABLE[what]:
                    ctx.error("E116", f"'{name.text}' is a keyword where a {what} is named in a "
                              f"condition, so this {what} could never be tested; rename it",
                              name.span)


def _claim(ctx: Context, seen: dict, kind: str, name: ast.Name, rule_file: ast.RuleFile,
           track: bool = True) -> bool:
    """Features and parameters share one namespace (the blackboard's); agents have their own."""
    if name.text in seen:
        other_kind, other = seen[name.text]
        ctx.error("E102", f"{kind} '{name.text}' is already defined as {_a(other_kind)} at "
                  f"{other.path}:{other.line}:{other.column}", name.span)
        return False
    seen[name.text] = (kind, name.span)
    if track:
        ctx.origin[name.text] = ctx.loaded.resolve(rule_file.path)
    return True


def _domain(ctx: Context, domain: tuple[ast.Quantity, ast.Quantity], what: str):
    lo, hi = domain
    unit = parse_unit(lo.unit)
    lo_si = lo.value * unit.scale
    hi_si = ctx.si(hi, unit.dimension, f"the upper end of {what}")
    if hi_si is None:
        return None
    if not lo_si < hi_si:
        ctx.error("E114", f"the domain of {what} must run from low to high, but "
                  f"{_fmt(lo.value)} is not below {_fmt(hi.value)}", lo.span)
        return None
    return unit.dimension, (lo_si, hi_si)


def _feature(ctx: Context, decl: ast.FeatureDecl, rule_file: ast.RuleFile) -> None:
    name = decl.name.text
    ctx.program_decls[name] = decl
    if decl.categorical:
        values: list[str] = []
        for value in decl.values:
            if value.text in values:
                ctx.error("E102", f"value '{value.text}' is listed twice in '{name}'", value.span)
            else:
                values.append(value.text)
        ctx.program.features[name] = Feature(name, decl.doc, None, None, None, False, None, {},
                                             tuple(values), decl)
        return
    checked = _domain(ctx, decl.domain, f"feature '{name}'")
    if checked is None:
        ctx.broken.add(name)
        return
    dimension, (lo, hi) = checked
    period = (hi - lo) if decl.circular else None
    sets: dict[str, FuzzySet] = {}
    for set_decl in decl.sets:
        if set_decl.name.text in sets:
            ctx.error("E102", f"set '{set_decl.name.text}' is defined twice on '{name}'",
                      set_decl.name.span)
            continue
        membership = _membership(ctx, set_decl, name, dimension, (lo, hi), period)
        if membership is not None:
            sets[set_decl.name.text] = FuzzySet(set_decl.name.text, membership, set_decl)
    ctx.program.features[name] = Feature(
        name, decl.doc, dimension, decl.domain[0].unit, (lo, hi), decl.circular,
        decl.rate_of.text if decl.rate_of else None, sets, (), decl,
    )


def _membership(ctx: Context, decl: ast.SetDecl, feature: str, dimension: Dimension,
                domain: tuple[float, float], period: float | None):
    shape = decl.shape.text
    if shape not in SHAPES:
        ctx.error("E114", f"unknown membership shape '{shape}'{suggest(shape, SHAPES)} "
                  f"(valid: {', '.join(SHAPES)})", decl.shape.span)
        return None
    if period is not None and shape.endswith("_shoulder"):
        ctx.error("E114", f"a {shape} has no end on a circular domain: it would be 1 for half a "
                  f"turn and then jump to 0; use a trapezoid", decl.shape.span)
        return None
    count, order = SHAPES[shape]
    if len(decl.args) != count:
        ctx.error("E114", f"{shape} takes {count} values ({order}), got {len(decl.args)}",
                  decl.span)
        return None
    what = f"set '{decl.name.text}' of '{feature}'"
    fdecl = ctx.program_decls.get(feature)
    unit = fdecl.domain[0].unit if fdecl is not None else None
    lo, hi = domain
    where = _range(lo, hi, unit)
    notes = (Note(f"the domain of '{feature}' is {where}", fdecl.name.span),) if fdecl else ()
    # A bare number takes the unit the set's other values are written in; the domain's unit
    # is certain only when they all use it too (`left_shoulder(5, 10 cm)` in [0 m, 1 m] means
    # 5 cm, not 5 m).
    written = {arg.unit for arg in decl.args if arg.unit is not None}
    set_unit = next(iter(written)) if len(written) == 1 else unit
    certain = not written or written == {unit}
    values = [ctx.si(arg, dimension, what, unit=set_unit, notes=notes, certain=certain)
              for arg in decl.args]
    if any(v is None for v in values):
        return None
    if period is None:  # before the order: `10 rad` for `10 deg` is out of order too
        checks = values[:1] if shape == "gaussian" else values
        for arg, value in zip(decl.args, checks, strict=False):
            if not lo - 1e-12 <= value <= hi + 1e-12:
                ctx.error("E105", *_outside(arg, value, unit, (lo, hi), what, feature),
                          arg.span, notes=notes, **_outside_fix(arg, unit, (lo, hi), where))
                return None
    if shape == "gaussian":
        if values[1] <= 0:
            ctx.error("E104", f"{what}: gaussian sigma must be positive", decl.args[1].span)
            return None
    else:
        ordered = all(a <= b for a, b in zip(values, values[1:], strict=False))
        proper = values[0] < values[-1] or shape == "interval"
        if not (ordered and proper):
            bad = next((i + 1 for i, (a, b) in enumerate(zip(values, values[1:], strict=False))
                        if a > b), len(values) - 1)
            ctx.error("E104", f"{what}: values out of order; {shape} needs {order}",
                      decl.args[bad].span)
            return None
    membership = canonical(shape, tuple(values), period)
    if period is not None:
        spread = max(membership.breakpoints) - min(membership.breakpoints)
        if spread > period + 1e-12 or not lo <= membership.centre <= hi:
            said = (f"it spans {shown(spread, unit)}, more than one turn ({shown(period, unit)})"
                    if spread > period + 1e-12 else
                    f"its centre {shown(membership.centre, unit)} lies outside {where}")
            ctx.error("E105", f"{what} must centre inside the circular domain and span at most "
                      f"one turn: {said}", decl.span, notes=notes,
                      help=f"shift its values by a whole turn ({shown(period, unit)}) so that "
                      f"its centre lies in {where}" if spread <= period + 1e-12 else
                      "narrow the set to at most one turn")
            return None
    _tunable_set(ctx, decl, feature, values, domain, period)
    return membership


def _outside(arg: ast.Quantity, value: float, unit: str | None, bounds: tuple[float, float],
             what: str, owner: str) -> tuple[str]:
    """'{what}: 10 rad (572.958 deg) lies outside [0 deg, 45 deg], the domain of 'f''."""
    written = f"{_fmt(arg.value)}" + (f" {arg.unit}" if arg.unit else "")
    converted = f" ({shown(value, unit)})" if arg.unit != unit else ""
    where = _range(*bounds, unit)
    return (f"{what}: {written}{converted} lies outside {where}, the domain of '{owner}'",)


def _outside_fix(arg: ast.Quantity, unit: str | None, bounds: tuple[float, float],
                 where: str) -> dict:
    """When the number written in the domain's unit fits, the unit is the likely mistake
    (`rad` typed for `deg`): a fix to confirm, not a certain one."""
    scale = parse_unit(unit).scale
    if arg.unit != unit and bounds[0] - 1e-12 <= arg.value * scale <= bounds[1] + 1e-12:
        meant = f"{_fmt(arg.value)}" + (f" {unit}" if unit else "")
        return {"help": f"did you mean '{meant}'? (the domain is written in {unit or 'no unit'})",
                "fix": Fix(f"write '{meant}'", (Edit(arg.span, meant),), safe=False)}
    return {"help": f"move it inside {where}, or widen the domain"}


def _tunable_set(ctx: Context, decl: ast.SetDecl, feature: str, values: list[float],
                 domain: tuple[float, float], period: float | None) -> None:
    """A set's tunable values may move only as far as keeps every choice a valid set: inside
    the domain, and clear of their neighbours' ranges, so the values stay in order."""
    if not any(arg.tune is not None for arg in decl.args):
        return
    shape, (lo, hi) = decl.shape.text, domain
    ranges = [ctx.tune_range_si(arg) or (v, v) for arg, v in zip(decl.args, values,
                                                                   strict=True)]
    label = f"{feature}.{decl.name.text}"
    if period is not None:
        lows = canonical(shape, tuple(r[0] for r in ranges), period)
        highs = canonical(shape, tuple(r[1] for r in ranges), period)
        spread = max(r[1] for r in ranges) - min(r[0] for r in ranges)
        if spread > period + 1e-12 or not all(lo <= m.centre <= hi for m in (lows, highs)):
            first = next(arg for arg in decl.args if arg.tune is not None)
            ctx.error("E122", f"the tune ranges of '{label}' let the set leave its circular "
                      "domain or span more than one turn", first.tune.span)
            return
    for i, arg in enumerate(decl.args):
        if arg.tune is None:
            continue
        if shape == "gaussian":
            ok = (lambda x: lo <= x <= hi) if i == 0 else (lambda x: x > 0)
            rule = ("a gaussian's mean lies in the domain" if i == 0
                    else "a gaussian's sigma is positive")
        else:
            below = ranges[i - 1][1] if i > 0 else -math.inf
            above = ranges[i + 1][0] if i + 1 < len(ranges) else math.inf
            # the first value must stay below the last (a < c), unless the set is an interval
            strict_below = i == len(ranges) - 1 and shape != "interval"
            strict_above = i == 0 and shape != "interval"
            first_of_last = ranges[-1][0] if strict_above else math.inf
            last_of_first = ranges[0][1] if strict_below else -math.inf

            def ok(x, below=below, above=above, first_of_last=first_of_last,
                   last_of_first=last_of_first):
                inside = period is not None or lo - 1e-12 <= x <= hi + 1e-12
                return (inside and below <= x <= above and x < first_of_last
                        and x > last_of_first)

            rule = (f"{shape} needs {SHAPES[shape][1].split(':')[0]} inside the domain of "
                    f"'{feature}', whatever its other values are tuned to")
        ctx.tunable(arg, f"{label}.{i + 1}", ok, rule)


def _parameter(ctx: Context, decl: ast.ParameterDecl) -> None:
    checked = _domain(ctx, decl.domain, f"parameter '{decl.name.text}'")
    if checked is not None:
        dimension, bounds = checked
        default = None
        if decl.default is not None:
            default = ctx.si(decl.default, dimension, f"the default of '{decl.name.text}'")
            if default is not None and not bounds[0] <= default <= bounds[1]:
                unit = decl.domain[0].unit
                where = _range(*bounds, unit)
                ctx.error("E105", *_outside(decl.default, default, unit, bounds,
                                            f"the default of '{decl.name.text}'",
                                            decl.name.text), decl.default.span,
                          **_outside_fix(decl.default, unit, bounds, where))
                default = None
        ctx.program.parameters[decl.name.text] = Parameter(
            decl.name.text, decl.doc, dimension, decl.domain[0].unit, bounds, decl, default)


def _rates(ctx: Context) -> None:
    """`rate of X` needs X numeric and a domain in X's unit per second."""
    for feature in list(ctx.program.features.values()):
        if feature.rate_of is None:
            continue
        span = feature.decl.rate_of.span
        source = ctx.program.features.get(feature.rate_of)
        if feature.rate_of in ctx.broken and ctx.visible(feature.rate_of, span):
            continue  # its error is at its declaration
        if source is None or not ctx.visible(feature.rate_of, span):
            ctx.error("E101", f"undefined feature '{feature.rate_of}'"
                      f"{suggest(feature.rate_of, ctx.program.features)}", span)
            continue
        if source.categorical:
            ctx.error("E103", f"'{feature.rate_of}' has crisp values; it has no rate of change",
                      span)
            continue
        wanted = tuple(a - b for a, b in zip(source.dimension, TIME, strict=True))
        if feature.dimension != wanted:
            ctx.error("E106", f"the rate of '{source.name}' is {_a(describe(wanted))}, but the "
                      f"domain of '{feature.name}' is {_a(describe(feature.dimension))}",
                      feature.decl.domain[0].span)

