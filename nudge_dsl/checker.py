"""Semantic checks of loaded rule files, and the checked `Program` they describe.

Checks run in two passes: first every definition (features with their sets, parameters,
agent names) is collected and validated, then every agent is checked against the definitions
its own file can see. Each problem is one `Diagnostic` with a stable code; the checker never
stops at the first one, so a user fixes a file in one go.
"""

from __future__ import annotations

import math

from . import ast
from .check_agents import check_agents
from .check_context import Context, number_text, shown, with_article, written_range
from .check_families import check_families
from .diagnostics import Diagnostic, Edit, Fix, Note
from .fuzzy import LOGICS, SHAPES, canonical
from .inputs import check_inputs
from .loader import Loaded
from .model import Feature, FuzzySet, Parameter, Program
from .suggestions import suggest
from .units import TIME, Dimension, describe, parse_unit


def check(loaded: Loaded, provided=None) -> tuple[Program | None, list[Diagnostic]]:
    """Check loaded files; the program is returned only when there is no error.
    `provided` (an `inputs.Provided`): what the runtime writes, to find features nothing
    provides (E126); None skips that check."""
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
        ctx.error("E102", f"{kind} '{name.text}' is already defined as "
                  f"{with_article(other_kind)} at {other.path}:{other.line}:{other.column}",
                  name.span)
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
                  f"{number_text(lo.value)} is not below {number_text(hi.value)}", lo.span)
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
    where = written_range(lo, hi, unit)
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
    written = f"{number_text(arg.value)}" + (f" {arg.unit}" if arg.unit else "")
    converted = f" ({shown(value, unit)})" if arg.unit != unit else ""
    where = written_range(*bounds, unit)
    return (f"{what}: {written}{converted} lies outside {where}, the domain of '{owner}'",)


def _outside_fix(arg: ast.Quantity, unit: str | None, bounds: tuple[float, float],
                 where: str) -> dict:
    """When the number written in the domain's unit fits, the unit is the likely mistake
    (`rad` typed for `deg`): a fix to confirm, not a certain one."""
    scale = parse_unit(unit).scale
    if arg.unit != unit and bounds[0] - 1e-12 <= arg.value * scale <= bounds[1] + 1e-12:
        meant = f"{number_text(arg.value)}" + (f" {unit}" if unit else "")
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
                where = written_range(*bounds, unit)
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
            ctx.error("E106", f"the rate of '{source.name}' is "
                      f"{with_article(describe(wanted))}, but the domain of '{feature.name}' is "
                      f"{with_article(describe(feature.dimension))}",
                      feature.decl.domain[0].span)

