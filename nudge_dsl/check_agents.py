"""Checks of agent declarations: their settings, their rules and the names the rules use."""

from __future__ import annotations

from dataclasses import dataclass, field

from . import ast
from .check_context import Context, defined_at, shown, written_range
from .check_families import family_visible, unknown_family
from .diagnostics import Edit, Fix, Note
from .fuzzy import HEDGES, LOGICS
from .model import Agent, CheckedRule, Otherwise, Reflex
from .suggestions import suggest
from .units import DIMENSIONLESS, TIME, parse_unit

_ALL = {"shape", "parameter", "signed", "sensor"}
_DECAYING = {"shape", "parameter", "signed"}
_PARAMETRIC = {"parameter", "signed"}

# setting -> (agent kinds that take it, kinds that must give it, what its value is)
SETTINGS: dict[str, tuple[set[str], set[str], str]] = {
    "half_life": (_DECAYING, _DECAYING, "a time such as '6 s'"),
    "threshold": (_DECAYING, _DECAYING, "a number in (0, 1)"),
    "floor": ({"shape"}, {"shape"}, "a number in [0, 1]"),
    "votes_for": ({"shape"}, set(), "the name of a trajectory family"),
    "parameter": (_PARAMETRIC, _PARAMETRIC, "the name of a declared parameter"),
    "step": (_PARAMETRIC, _PARAMETRIC, "a quantity in the parameter's unit, such as '2 cm'"),
    "publishes": ({"sensor"}, set(), "the name of the value it publishes"),
    "otherwise": (_ALL, _ALL, "'ignore' or an action such as 'inhibit 0.05'"),
    "logic": (_ALL, set(), f"one of {', '.join(LOGICS)}"),
    "reflex_level": (_DECAYING, set(), "a number in (0, 1]"),
}

_VERBS = {"sensor": ("level",), "other": ("excite", "inhibit", "dampen")}
KIND_WORDS = {"shape": "shape", "parameter": "parameter", "signed": "signed parameter",
              "sensor": "sensor"}


@dataclass(slots=True)
class _CleanTests:
    """What checking a test found, kept so that each is checked once: what a test says
    depends only on its words and on what its file can see, and a network's agents test
    the same few (10,000 agents make 300,000 tests). `words` is program-wide: the feature of
    each test's words (feature, set, hedges) that checked without a word said where it was
    visible; `visible` is for the file being checked: whether it sees each feature."""

    words: dict[tuple, str] = field(default_factory=dict)
    visible: dict[str, bool] = field(default_factory=dict)


def check_agents(ctx: Context) -> None:
    clean = _CleanTests()
    for rule_file in ctx.loaded.files:
        logic = _file_logic(ctx, rule_file)
        clean.visible = {}  # a new file sees other names
        for item in rule_file.items:
            if isinstance(item, ast.AgentDecl):
                agent = _agent(ctx, item, logic, clean)
                if agent is not None and item.name.text not in ctx.program.agents:
                    ctx.program.agents[item.name.text] = agent


def _file_logic(ctx: Context, rule_file: ast.RuleFile) -> str:
    """A file's `logic:` holds for every agent in it, wherever it stands; once per file."""
    statements = rule_file.of_type(ast.Logic)
    for extra in statements[1:]:
        ctx.error("E102", "'logic' is set twice in this file (first at line "
                  f"{statements[0].span.line})", extra.span)
    if statements and statements[0].name.text in LOGICS:
        return statements[0].name.text
    return "min_max"


def _agent(ctx: Context, decl: ast.AgentDecl, file_logic: str, clean: _CleanTests
           ) -> Agent | None:
    before = len(ctx.diagnostics)
    kind_word = KIND_WORDS[decl.kind]
    given: dict[str, ast.Setting] = {}
    for setting in decl.settings:
        key = setting.key.text
        if key not in SETTINGS:
            valid = [k for k, (kinds, _, _) in SETTINGS.items() if decl.kind in kinds]
            ctx.error("E113", f"unknown setting '{key}'{suggest(key, valid)} (a {kind_word} "
                      f"agent takes: {', '.join(valid)})", setting.key.span)
        elif decl.kind not in SETTINGS[key][0]:
            ctx.error("E113", f"a {kind_word} agent has no '{key}' setting", setting.key.span)
        elif key in given:
            ctx.error("E102", f"setting '{key}' is given twice", setting.key.span)
        else:
            given[key] = setting
    for key, (_, required, meaning) in SETTINGS.items():
        if decl.kind in required and key not in given:
            ctx.error("E113", f"{kind_word} agent '{decl.name.text}' needs '{key}: ...' "
                      f"({meaning})", decl.name.span)
    values = {key: _setting(ctx, decl, setting) for key, setting in given.items()}
    if decl.kind == "shape":
        _votes_for(ctx, decl, given.get("votes_for"))
    parameter = ctx.program.parameters.get(values.get("parameter") or "")
    if "step" in given:
        values["step"] = _step(ctx, decl, given["step"], parameter)
    rules = tuple(_rule(ctx, decl, rule, i, clean) for i, rule in enumerate(decl.rules))
    labels: set[str] = set()
    for rule in decl.rules:
        if rule.name is not None:
            if rule.name.text in labels:
                ctx.error("E102", f"rule '{rule.name.text}' is named twice in "
                          f"'{decl.name.text}'", rule.name.span)
            labels.add(rule.name.text)
    if len(ctx.diagnostics) > before or any(r is None for r in rules):
        return None
    return Agent(
        kind=decl.kind, name=decl.name.text, doc=decl.doc,
        logic=values.get("logic") or file_logic,
        otherwise=values.get("otherwise") or Otherwise("ignore"),
        rules=rules, decl=decl,
        half_life=values.get("half_life"), threshold=values.get("threshold"),
        floor=values.get("floor"),
        votes_for=values.get("votes_for") or (decl.name.text if decl.kind == "shape" else None),
        parameter=values.get("parameter"), step=values.get("step"),
        publishes=values.get("publishes") or (
            decl.name.text if decl.kind == "sensor" else None),
        reflex_level=values.get("reflex_level") or 0.5,
    )


def _votes_for(ctx: Context, decl: ast.AgentDecl, setting: ast.Setting | None) -> None:
    """A shape agent votes for a declared family: its `votes_for`, else its own name."""
    name = setting.value if setting is not None else decl.name
    if not isinstance(name, ast.Name):
        return  # reported as a malformed setting
    if name.text in ctx.program.families and family_visible(ctx, name.text, name.span):
        return
    if name.text in ctx.family_origin and name.text not in ctx.program.families:
        return  # the family has errors of its own, reported at its declaration
    if setting is None and name.text not in ctx.program.families:
        ctx.error("E101", f"shape agent '{name.text}' votes for the family of its own name, "
                  f"and there is none{suggest(name.text, ctx.program.families)}; declare "
                  "'family "
                  f"{name.text}' or say 'votes_for: <family>'", name.span)
        return
    unknown_family(ctx, name)


def _step(ctx: Context, decl: ast.AgentDecl, setting: ast.Setting, parameter) -> float | None:
    """A quantity in the parameter's unit; positive for a signed agent, non-zero otherwise."""
    if not isinstance(setting.value, ast.Quantity):
        ctx.error("E113", f"'step' expects {SETTINGS['step'][2]}", setting.span)
        return None
    if parameter is None:
        return None  # the undefined parameter is reported already
    unit = parameter.unit
    note = defined_at(f"parameter '{parameter.name}'", parameter.decl.name.span)
    step = ctx.si(setting.value, parameter.dimension, f"the step of '{parameter.name}'",
                  unit=unit, notes=(note,))
    lo, hi = parameter.bounds
    if step is not None and abs(step) > hi - lo:
        scale = parse_unit(unit).scale
        written = f"{setting.value.value:g} {setting.value.unit or ''}".strip()
        same = setting.value.unit == unit
        help = (f"a step is one change of '{parameter.name}', a small part of its range; such "
                f"as '{(hi - lo) / scale / 10:.3g} {unit}'")
        fix = None
        if not same and abs(setting.value.value) * scale <= hi - lo:
            meant = f"{setting.value.value:g} {unit}"
            help = f"did you mean '{meant}'? ({help})"
            fix = Fix(f"write '{meant}'", (Edit(setting.value.span, meant),), safe=False)
        ctx.error("E114", f"the step of '{parameter.name}' is {written}"
                  f"{'' if same else f' ({shown(abs(step), unit)})'}, more than its whole "
                  f"range {written_range(lo, hi, unit)} "
                  f"({shown(hi - lo, unit)})", setting.value.span, help=help,
                  notes=(Note(f"'{parameter.name}' is in {written_range(lo, hi, unit)}",
                              parameter.decl.name.span),), fix=fix)
        return None
    if step is not None and (step <= 0 if decl.kind == "signed" else step == 0):
        need = "positive (the sign comes from the confidence)" if decl.kind == "signed" \
            else "non-zero"
        ctx.error("E114", f"the step must be {need}, got {setting.value.value:g}",
                  setting.value.span)
        return None
    if step is not None:
        ctx.tunable(setting.value, f"{decl.name.text}.step", lambda x: x * step > 0,
                    "a step keeps its sign")
    return step


def _setting(ctx: Context, decl: ast.AgentDecl, setting: ast.Setting):
    key, value = setting.key.text, setting.value
    meaning = SETTINGS[key][2]
    wrong = f"'{key}' expects {meaning}"
    if key in ("votes_for", "parameter", "publishes", "logic"):
        if not isinstance(value, ast.Name):
            ctx.error("E113", wrong, setting.span)
            return None
        if key == "logic" and value.text not in LOGICS:
            ctx.error("E113", f"unknown logic '{value.text}'; valid: {', '.join(LOGICS)}",
                      value.span)
            return None
        if key == "parameter" and not (value.text in ctx.program.parameters
                                       and ctx.visible(value.text, value.span)):
            ctx.error("E101", f"undefined parameter '{value.text}'"
                      f"{suggest(value.text, ctx.program.parameters)}", value.span)
            return None
        return value.text
    if key == "otherwise":
        return _otherwise(ctx, decl, value, wrong, setting.span)
    if key == "step":
        return None  # converted once the parameter (and so its unit) is known
    if not isinstance(value, ast.Quantity):
        ctx.error("E113", wrong, setting.span)
        return None
    if key == "half_life":
        seconds = ctx.si(value, TIME, "a half-life")
        if seconds is not None and seconds <= 0:
            ctx.error("E108", f"half-life must be positive, got {value.value:g}", value.span)
            return None
        if seconds is not None:
            ctx.tunable(value, f"{decl.name.text}.half_life", lambda x: x > 0,
                        "a half-life must be positive")
        return seconds
    number = ctx.si(value, DIMENSIONLESS, f"'{key}'")
    if number is None:
        return None
    code, ok, where = _LIMITS[key]
    if not ok(number):
        ctx.error(code, f"{key.replace('_', ' ')} must lie {where}, got {number:g}", value.span,
                  **_fraction_help(value, number, ok, key, where))
        return None
    ctx.tunable(value, f"{decl.name.text}.{key}", ok,
                f"{key.replace('_', ' ')} must lie {where}")
    return number


# setting -> (code, whether a value is allowed, where it must lie)
_LIMITS = {"threshold": ("E109", lambda x: 0.0 < x < 1.0, "inside (0, 1)"),
           "floor": ("E110", lambda x: 0.0 <= x <= 1.0, "inside [0, 1]"),
           "reflex_level": ("E109", lambda x: 0.0 < x <= 1.0, "inside (0, 1]")}


def _fraction_help(quantity: ast.Quantity, number: float, ok, setting: str | None,
                   where: str) -> dict:
    """These numbers are fractions of full confidence. A setting written as a percentage
    (`threshold: 25`) is the usual slip; an amount above 1 has no one likely meaning."""
    if setting is not None and quantity.unit is None and number >= 10 and ok(number / 100):
        meant = f"{number / 100:g}"
        return {"help": f"write a fraction: '{setting}: {meant}' (or '{setting}: {number:g} "
                f"percent')",
                "fix": Fix(f"write '{meant}'", (Edit(quantity.span, meant),), safe=False)}
    if setting is not None:
        return {"help": f"write a fraction {where}, such as '{setting}: 0.5'"}
    return {"help": "write a fraction of full confidence, from 0 to 1: '1' for all of it, "
            "'0.3' for a third"}


def _otherwise(ctx: Context, decl: ast.AgentDecl, value, wrong: str, span: ast.Span):
    if isinstance(value, ast.Name):
        if value.text != "ignore":
            ctx.error("E113", wrong, value.span)
            return None
        return Otherwise("ignore")
    if not isinstance(value, ast.Confidence):
        ctx.error("E115", f"{wrong}; a reflex change cannot be a default", span)
        return None
    amount = _amount(ctx, decl, value, f"{decl.name.text}.otherwise")
    return None if amount is None else Otherwise(value.verb, amount)


def _amount(ctx: Context, decl: ast.AgentDecl, action: ast.Confidence,
            label: str) -> float | None:
    verbs = _VERBS["sensor" if decl.kind == "sensor" else "other"]
    if action.verb not in verbs:
        ctx.error("E115", f"a {KIND_WORDS[decl.kind]} agent cannot '{action.verb}'; it can: "
                  f"{', '.join(verbs)}", action.span)
        return None
    return _unit_interval(ctx, action.amount, f"the amount to {action.verb}", label)


def _unit_interval(ctx: Context, quantity: ast.Quantity, what: str,
                   label: str) -> float | None:
    number = ctx.si(quantity, DIMENSIONLESS, what)
    if number is not None and not 0.0 <= number <= 1.0:
        ctx.error("E107", f"{what} must lie in [0, 1], got {number:g}", quantity.span,
                  **_fraction_help(quantity, number, lambda x: 0.0 <= x <= 1.0, None,
                                   "in [0, 1]"))
        return None
    if number is not None:
        ctx.tunable(quantity, label, lambda x: 0.0 <= x <= 1.0, f"{what} must lie in [0, 1]")
    return number


def _rule(ctx: Context, decl: ast.AgentDecl, rule: ast.Rule, index: int,
          clean: _CleanTests) -> CheckedRule | None:
    before = len(ctx.diagnostics)
    features = _features(ctx, rule.condition, clean)
    label = f"{decl.name.text}.{rule.label(index)}"
    weight = 1.0 if rule.weight is None else _unit_interval(ctx, rule.weight, "a rule weight",
                                                            f"{label}.weight")
    reflex, amount, verb = None, 0.0, "change"
    if rule.kind == "reflex":
        if not isinstance(rule.action, ast.Change):
            ctx.error("E115", "a reflex changes a parameter at once: 'then change <parameter> "
                      "by <quantity>'", rule.action.span)
        elif decl.kind == "sensor":
            ctx.error("E115", "a sensor agent only publishes a value; it has no reflexes",
                      rule.span)
        else:
            reflex = _reflex(ctx, rule.action, features, label)
        if rule.weight is not None:
            ctx.error("E115", "a reflex has no weight: it fires whole or not at all (see "
                      "'reflex_level')", rule.weight.span)
    elif isinstance(rule.action, ast.Change):
        ctx.error("E115", "a rule that changes a parameter at once must be written "
                  "'reflex ...', not 'rule ...'", rule.span)
    else:
        verb, amount = rule.action.verb, _amount(ctx, decl, rule.action,
                                                 f"{label}.{rule.action.verb}")
    if len(ctx.diagnostics) > before:
        return None
    return CheckedRule(rule.label(index), rule.kind, rule.condition, verb, amount or 0.0,
                       weight, reflex, tuple(dict.fromkeys(features)), rule)


def _features(ctx: Context, condition: ast.Condition, clean: _CleanTests) -> list[str]:
    """The feature each test of the condition reads (a test in error reads none). A test
    whose words checked clean before is only asked whether its file sees the feature; a
    test that said anything is checked in full wherever it stands."""
    features = []
    for test in ast.walk_tests(condition):
        hedges = test.hedges
        words = (test.feature.text, test.set.text,
                 tuple([h.text for h in hedges]) if hedges else ())
        name = clean.words.get(words)
        if name is not None:
            seen = clean.visible.get(name)
            if seen is None:
                seen = clean.visible[name] = ctx.visible(name, test.feature.span)
            if seen:
                features.append(name)
                continue
        before = len(ctx.diagnostics)
        name = _test(ctx, test)
        if name is not None and len(ctx.diagnostics) == before:
            clean.words[words] = name  # it checked clean, so its file sees the feature
        if name:
            features.append(name)
    return features


def _test(ctx: Context, test: ast.Test) -> str | None:
    name = test.feature.text
    feature = ctx.program.features.get(name)
    if feature is None or not ctx.visible(name, test.feature.span):
        if name in ctx.broken and ctx.visible(name, test.feature.span):
            return None  # the feature's own error says it all
        if name in ctx.program.features:
            ctx.error("E101", f"feature '{name}' is defined in another file; add a 'use' of it",
                      test.feature.span)
        else:
            ctx.error("E101", f"undefined feature '{name}'{suggest(name, ctx.program.features)}",
                      test.feature.span)
        return None
    set_name = test.set.text
    if feature.categorical:
        for hedge in test.hedges:
            ctx.error("E103", f"hedge '{hedge.text}' means nothing on the crisp values of "
                      f"'{name}'", hedge.span)
        if set_name not in feature.values:
            ctx.error("E103", f"'{set_name}' is not a value of '{name}'"
                      f"{suggest(set_name, feature.values)} (its values: "
                      f"{', '.join(feature.values)})", test.set.span)
        return name
    for hedge in test.hedges:
        if hedge.text not in HEDGES:
            ctx.error("E103", f"unknown hedge '{hedge.text}'", hedge.span)
    if set_name not in feature.sets:
        owners = [f for f in ctx.program.features.values()
                  if set_name in f.sets or set_name in f.values]
        if set_name in {s.name.text for s in feature.decl.sets}:
            return name  # the set itself is invalid and was reported at its definition
        if owners:
            ctx.error("E103", f"set '{set_name}' belongs to '{owners[0].name}', not to "
                      f"'{name}' (sets of '{name}': {', '.join(feature.sets) or 'none'})",
                      test.set.span, notes=(defined_at(f"'{name}'", feature.decl.name.span),
                                            defined_at(f"'{owners[0].name}'",
                                                       owners[0].decl.name.span)))
        else:
            ctx.error("E101", f"undefined set '{set_name}' of '{name}'"
                      f"{suggest(set_name, feature.sets)}", test.set.span)
    return name


def _reflex(ctx: Context, change: ast.Change, features: list[str], label: str) -> Reflex | None:
    parameter = ctx.program.parameters.get(change.parameter.text)
    if parameter is None or not ctx.visible(change.parameter.text, change.parameter.span):
        ctx.error("E101", f"undefined parameter '{change.parameter.text}'"
                  f"{suggest(change.parameter.text, ctx.program.parameters)}",
                  change.parameter.span)
        return None
    what = f"a change of '{parameter.name}'"
    by = ctx.si(change.by, parameter.dimension, what)
    at_most = None
    if change.at_most is not None:
        at_most = ctx.si(change.at_most, parameter.dimension, f"the limit of {what}")
        if at_most is not None and at_most <= 0:
            ctx.error("E114", "'at most' must be positive", change.at_most.span)
            at_most = None
    per = None
    if change.per_feature is not None:
        feature = ctx.program.features.get(change.per_feature.text)
        if feature is None or not ctx.visible(change.per_feature.text, change.per_feature.span):
            ctx.error("E101", f"undefined feature '{change.per_feature.text}'",
                      change.per_feature.span)
            return None
        if feature.categorical:
            ctx.error("E103", f"'{feature.name}' has crisp values; a change cannot scale with "
                      f"it", change.per_feature.span)
            return None
        per = ctx.si(change.per, feature.dimension, f"the scale of '{feature.name}'")
        if per is not None and per <= 0:
            ctx.error("E114", "the scale after 'per' must be positive", change.per.span)
            per = None
        features.append(feature.name)
    if by is None or (change.per_feature is not None and per is None):
        return None
    if change.at_most is not None and at_most is None:
        return None
    ctx.tunable(change.by, f"{label}.by", lambda x: x * by > 0,
                "a reflex's change keeps its sign (else it would act the other way)")
    for quantity, value, part in ((change.per, per, "per"), (change.at_most, at_most,
                                                             "at_most")):
        if quantity is not None and value is not None:
            ctx.tunable(quantity, f"{label}.{part}", lambda x: x > 0, f"'{part}' is positive")
    return Reflex(parameter.name, by, per, change.per_feature.text if change.per_feature
                  else None, at_most)

