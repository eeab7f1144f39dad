"""An agent's per-impulse part as a FuzzyLite Language (FLL) engine: text only.

What one impulse does to an agent is a Takagi-Sugeno system: every rule's condition is a
fuzzy activation, and the confidence change is the sum of the rules' constants weighted by
those activations. So it maps onto an FLL engine with a `WeightedSum` output of `Constant`
terms, one term per rule (each rule's amount times its weight, signed: excite +, inhibit -).

Three details make the engine agree with `CompiledAgent.evaluate_one` (to rounding):

- `otherwise`: pyfuzzylite's weighted defuzzifiers give NaN when every activation is zero,
  and the output's `default:` replaces a NaN. So every rule of the agent concludes on every
  output (a rule that does not move that output with a zero constant) and the `default:` is
  the `otherwise` amount: the default applies exactly when no rule fired.
- Circular features (angles): FLL has no circular domain, so each set of one is a `Function`
  term that wraps its input into the turn centred on the set with the same arithmetic the
  compiler emits (`%` is pyfuzzylite's remainder, which has the divisor's sign, as Python's).
- Categorical features become numbers: the input is the index of the value (in the order
  the engine's comment lists), and each value a crisp `Rectangle` around its index.

Decay (`half_life`), the vote (`threshold`, `floor`, `step`) and reflexes act across impulses
or on parameters, which FLL has no word for; the engine names them in its header comment.
Nothing here imports a fuzzy-logic library: the output is text, checked against pyfuzzylite
by tests/peers/test_fuzzylite.py.
"""

from __future__ import annotations

import math
import re

from . import ast
from .fuzzy import Membership
from .model import Agent, CheckedRule, Feature, Program

FLL_VERSION = "pyfuzzylite 8 (FuzzyLite Language 7)"
_NORMS = {"min_max": ("Minimum", "Maximum"), "product": ("AlgebraicProduct", "AlgebraicSum")}
_SIGN = {"excite": 1.0, "inhibit": -1.0, "dampen": 1.0}
_RESERVED = {"if", "is", "then", "and", "or", "with", "not", "very", "somewhat", "any",
             "extremely", "seldom", "rule"}


class ExportError(ValueError):
    """An agent that FLL cannot express; the message names the agent and what is missing."""


def export_program(program: Program) -> dict[str, str]:
    """Every agent of a checked program as FLL text, by agent name, in the program's order."""
    return {name: export_agent(agent, program.features)
            for name, agent in program.agents.items()}


def categories(feature: Feature, agent: Agent) -> tuple[str, ...]:
    """The values a categorical input's index stands for: the declared ones, then any other
    value the agent's rules test, in first-use order."""
    seen = dict.fromkeys(feature.values)
    for rule in agent.rules:
        for test in _tests(rule.condition):
            if test.feature.text == feature.name:
                seen.setdefault(test.set.text, None)
    return tuple(seen)


def export_agent(agent: Agent, features: dict[str, Feature]) -> str:
    """One agent as an FLL engine named after it."""
    conjunction, disjunction = _NORMS[agent.logic]
    lines = _header(agent)
    lines += [f"Engine: {_name(agent.name)}"]
    if agent.doc:
        lines.append(f"  description: {_text(agent.doc)}")
    for name in agent.reads:
        lines += _input(features[name], agent)
    outputs = _outputs(agent)
    terms = {output: _terms(agent, output) for output in outputs}
    for output in outputs:
        lines += _output(agent, output, terms[output])
    lines += ["RuleBlock: rules", "  enabled: true", f"  conjunction: {conjunction}",
              f"  disjunction: {disjunction}", "  implication: AlgebraicProduct",
              "  activation: General"]
    for k, rule in enumerate(agent.rules):
        antecedent = _condition(rule.condition, features, negate=False, top=True)
        consequent = " and ".join(f"{output} is {terms[output][k][0]}" for output in outputs)
        weight = f" with {rule.weight!r}" if outputs == ("level",) and rule.weight != 1.0 \
            else ""
        lines.append(f"  rule: if {antecedent} then {consequent}{weight}")
    return "\n".join(lines) + "\n"


# ---- parts ----------------------------------------------------------------------------------

def _header(agent: Agent) -> list[str]:
    outside = []
    if agent.half_life is not None:
        outside.append(f"half_life {agent.half_life:g} s (the confidence decays between "
                       "impulses)")
    for key in ("threshold", "floor", "step"):
        value = getattr(agent, key)
        if value is not None:
            outside.append(f"{key} {value:g}")
    if agent.votes_for:
        outside.append(f"the vote for family {agent.votes_for}")
    if agent.parameter:
        outside.append(f"the requests to change parameter {agent.parameter}")
    reflexes = [r.label for r in agent.rules if r.reflex is not None]
    if reflexes:
        outside.append("the parameter changes of reflexes " + ", ".join(reflexes)
                       + " (their rules are here, concluding nothing)")
    kind = {"shape": "shape agent", "parameter": "parameter agent",
            "signed": "signed parameter agent", "sensor": "sensor agent"}[agent.kind]
    source = agent.decl.span.path if getattr(agent.decl, "span", None) else None
    lines = [f"# nudge {kind} '{agent.name}'" + (f", from {source}" if source else ""),
             "# The per-impulse part only: each rule's activation and the agent's "
             + ("published level." if agent.kind == "sensor" else "confidence change."),
             "# Inputs are in SI units (radians, metres, newtons, seconds) and must all be "
             "given:",
             "# nudge's rules that read a missing feature do not fire, which FLL cannot say."]
    if outside:
        lines.append("# Outside FLL, kept by nudge's runtime: " + "; ".join(outside) + ".")
    return lines


def _input(feature: Feature, agent: Agent) -> list[str]:
    lines = [f"InputVariable: {_name(feature.name)}"]
    if feature.categorical:
        values = categories(feature, agent)
        doc = (feature.doc + "; " if feature.doc else "") + "categorical, the value's index: " \
            + ", ".join(f"{i} {v}" for i, v in enumerate(values))
        lines += [f"  description: {_text(doc)}", "  enabled: true",
                  f"  range: 0.000 {max(len(values) - 1, 0)!r}", "  lock-range: false"]
        lines += [f"  term: {_name(v)} Rectangle {i - 0.25!r} {i + 0.25!r}"
                  for i, v in enumerate(values)]
        return lines
    low, high = feature.domain
    doc = feature.doc or ""
    if feature.circular:
        doc += f"{'; ' if doc else ''}circular, period {feature.period!r}"
    if doc:
        lines.append(f"  description: {_text(doc)}")
    lines += ["  enabled: true", f"  range: {low!r} {high!r}", "  lock-range: false"]
    for name, fuzzy_set in feature.sets.items():
        lines.append(f"  term: {_name(name)} {_term(fuzzy_set.membership)}")
    return lines


def _term(m: Membership) -> str:
    """A set as an FLL term: the native shape, or a `Function` that wraps a circular input."""
    if m.period is not None:
        return "Function " + _function(m)
    if m.shape == "gaussian":
        mean, sigma = m.params
        return f"Gaussian {mean!r} {sigma!r}"
    a, b, c, d = m.params
    if math.isinf(a) and math.isinf(d):
        return "Rectangle -1e308 1e308"
    if math.isinf(a):
        return f"Ramp {d!r} {c!r}"
    if math.isinf(d):
        return f"Ramp {a!r} {b!r}"
    if a == b and c == d:
        return f"Rectangle {a!r} {d!r}"
    if b == c:
        return f"Triangle {a!r} {b!r} {d!r}"
    return f"Trapezoid {a!r} {b!r} {c!r} {d!r}"


def _plus(x: str, constant: float) -> str:
    """`x + constant`, written without a negative literal (`x - 1.5`), which FLL's
    function parser would read as a subtraction anyway."""
    return f"{x} - {-constant!r}" if constant < 0 or (constant == 0 and
                                                      math.copysign(1, constant) < 0) \
        else f"{x} + {constant!r}"


def _num(value: float) -> str:
    """A number in a `Function` formula: FLL's parser has no negative literal (`-` is always
    the binary operator), so a negative one is written `(0.0 - v)`, which is exactly -v."""
    return f"(0.0 - {-value!r})" if value < 0 else repr(value)


def _function(m: Membership) -> str:
    """The compiler's formula (codegen.Emitter) for a set of a circular feature, in FLL's
    function syntax: the same operations in the same order."""
    c, p, h = m.centre, m.period, m.period / 2.0
    w = f"(({_plus('x', h - c)}) % {p!r} {'-' if c - h < 0 else '+'} {abs(c - h)!r})"
    if m.shape == "gaussian":
        mean, sigma = m.params
        return f"exp(0.0 - 0.5 * (({_plus(w, -mean)}) * {1.0 / sigma!r}) ^ 2)"
    a, b, cc, d = m.params
    edges = []
    if not math.isinf(a):
        edges.append(f"ge({w}, {_num(a)})" if a == b else
                     f"({_plus(w, -a)}) * {1.0 / (b - a)!r}")
    if not math.isinf(d):
        edges.append(f"le({w}, {_num(d)})" if cc == d else
                     f"({_num(d)} - {w}) * {1.0 / (d - cc)!r}")
    if not edges:
        return "1.0"
    inner = edges[0] if len(edges) == 1 else f"min({edges[0]}, {edges[1]})"
    return f"max(0.0, min(1.0, {inner}))"


def _outputs(agent: Agent) -> tuple[str, ...]:
    if agent.kind == "sensor":
        return ("level",)
    dampens = agent.otherwise.verb == "dampen" or any(r.verb == "dampen" for r in agent.rules)
    return ("delta", "dampen") if dampens else ("delta",)


def _terms(agent: Agent, output: str) -> list[tuple[str, float]]:
    """(term name, constant) for each rule on `output`; unique names from the labels."""
    taken: set[str] = set()
    terms = []
    for rule in agent.rules:
        name = _unique(_name(re.sub(r"\W", "_", rule.label)), taken)
        terms.append((name, _constant(rule, output)))
    return terms


def _constant(rule: CheckedRule, output: str) -> float:
    """What the compiler multiplies the activation by: sign * amount * weight."""
    if output == "level":
        return rule.amount if rule.verb == "level" else 0.0
    verbs = ("dampen",) if output == "dampen" else ("excite", "inhibit")
    return _SIGN[rule.verb] * rule.amount * rule.weight if rule.verb in verbs else 0.0


def _output(agent: Agent, output: str, terms: list[tuple[str, float]]) -> list[str]:
    other = agent.otherwise
    default = 0.0
    if output == "level" and other.verb == "level":
        default = other.amount
    elif output == "delta" and other.verb in ("excite", "inhibit"):
        default = _SIGN[other.verb] * other.amount
    elif output == "dampen" and other.verb == "dampen":
        default = other.amount
    doc = {"delta": "the confidence change: excite adds, inhibit subtracts; the default is "
                    "'otherwise', when no rule fired",
           "dampen": "the pull toward zero, applied after delta; the default is 'otherwise', "
                     "when no rule fired",
           "level": f"the value published as {agent.publishes or agent.name}: the "
                    "weighted average of the fired rules' levels; the default is "
                    "'otherwise'"}[output]
    reach = max([abs(v) for _, v in terms] + [abs(default), 1.0])
    low = 0.0 if output != "delta" else -sum(abs(v) for _, v in terms) - abs(default)
    high = reach if output != "delta" else sum(abs(v) for _, v in terms) + abs(default)
    lines = [f"OutputVariable: {output}", f"  description: {doc}", "  enabled: true",
             f"  range: {low!r} {max(high, 1.0)!r}", "  lock-range: false",
             "  aggregation: none",
             "  defuzzifier: " + ("WeightedAverage" if output == "level" else "WeightedSum")
             + " TakagiSugeno",
             f"  default: {default!r}", "  lock-previous: false"]
    lines += [f"  term: {name} Constant {value!r}" for name, value in terms]
    return lines


def _condition(node: ast.Condition, features: dict[str, Feature], *, negate: bool,
               top: bool = False) -> str:
    """A condition in FLL. FLL negates only propositions (the `not` hedge), so `not (...)`
    is pushed down by De Morgan (exact for min and max; for product logic, to rounding)."""
    if isinstance(node, ast.Test):
        feature = features[node.feature.text]
        hedges = [] if feature.categorical else [h.text for h in node.hedges]
        words = (["not"] if node.negated != negate else []) + hedges
        return " ".join([_name(feature.name), "is", *words, _name(node.set.text)])
    if isinstance(node, ast.Not):
        return _condition(node.operand, features, negate=not negate, top=top)
    conjunction = isinstance(node, ast.And) != negate
    word = " and " if conjunction else " or "
    parts = [_condition(op, features, negate=negate) for op in node.operands]
    text = parts[0]
    for k, part in enumerate(parts[1:]):  # left to right, as the compiler folds
        text = f"{text}{word}{part}" if k == 0 else f"({text}){word}{part}"
    return text if top else f"({text})"


def _tests(node: ast.Condition):
    if isinstance(node, ast.Test):
        yield node
    elif isinstance(node, ast.Not):
        yield from _tests(node.operand)
    else:
        for operand in node.operands:
            yield from _tests(operand)


def _name(name: str) -> str:
    if name in _RESERVED or not re.fullmatch(r"[A-Za-z_]\w*", name):
        raise ExportError(f"'{name}' cannot be an FLL name (a reserved word or not an "
                          "identifier); rename it in the rule file")
    return name


def _unique(name: str, taken: set[str]) -> str:
    candidate, k = name, 2
    while candidate in taken:
        candidate, k = f"{name}_{k}", k + 1
    taken.add(candidate)
    return candidate


def _text(text: str) -> str:
    return " ".join(text.split())
