"""Random rule files derived from the grammar itself (`nudge_dsl/nudge.lark`).

Mutating the shipped files only explores their neighbourhood; a random derivation over the
grammar's rules reaches every construct (tune ranges, arcs, geometry, hedges, nesting) in
combinations nobody wrote. lark has no generator, so this is a small one: the grammar is
compiled by lark (optionals and repetitions become plain alternatives), each nonterminal is
expanded by a seeded random choice, and past a depth bound only the alternatives that end
soonest are taken. Terminals come from their literal text or a pattern-specific generator.

Names are not random identifiers: which name a slot takes depends on the grammar rule it
stands in (a set name after `is`, a shape after `=` in a set, a parameter in an expression),
drawn mostly from small pools shared by declarations and references, so that a file refers
to things it declares as well as to things it does not. Half the files start with a prelude
of valid declarations, and agents often get their required settings, so a good share of
files passes the checker and reaches the linter and the compiler.

Used by `test_dsl_grammar_fuzz.py` and `benches/bench_fuzz.py`.
"""

from __future__ import annotations

import random
from functools import cache
from pathlib import Path

from lark import Lark
from lark.lexer import PatternStr

GRAMMAR = Path(__file__).resolve().parents[2] / "nudge_dsl" / "nudge.lark"
MAX_DEPTH = 14  # past this, only the alternatives that terminate soonest

FEATURES = ["f", "g", "spot", "angle", "push", "speed"]
SETS = ["lo", "mid", "hi", "ahead", "behind", "firm", "light"]
VALUES = ["corner", "side", "yes", "no"]
PARAMETERS = ["size", "width", "gain"]
FAMILIES = ["a", "tri", "arc"]  # shape agents vote for the family of their own name
VERTICES = ["p", "q", "r", "s"]
SEGMENTS = ["pq", "qr", "rp", "bow"]
SHAPES = ["triangle", "trapezoid", "left_shoulder", "right_shoulder", "gaussian", "interval"]
FUNCTIONS = ["min", "max", "abs", "sqrt", "sin", "cos", "tan"]
LOGICS = ["min_max", "product"]
SETTING_KEYS = ["half_life", "threshold", "floor", "otherwise", "parameter", "step",
                "reflex_level", "logic", "votes_for", "publishes"]
FAMILY_KEYS = ["uses", "dwell", "color"]
LABELS = ["r1", "r2", "grow", "shrink"]
ODD = ["not", "very", "somewhat", "path", "distance", "is", "x", "_", "tune", "feature"]
UNITS = ["cm", "m", "mm", "deg", "rad", "s", "ms", "N", "kN", "percent", "m/s", "/s", "Hz",
         "kg", "deg/s", "min", "h"]
NUMBERS = ["0", "1", "0.5", "0.2", "0.8", "2", "5", "10", "20", "40", "90", "180", "-1",
           "-90", "-180", ".5", "1e3", "1e-9", "1e308", "1e999", "+3", "0.0", "3.", "360"]

KINDS = {"shape": ["half_life", "threshold", "floor", "otherwise"],
         "parameter": ["parameter", "step", "half_life", "threshold", "otherwise"],
         "signed": ["parameter", "step", "half_life", "threshold", "otherwise"],
         "sensor": ["otherwise"]}

PRELUDE = """feature f "a plain number" in [0, 1] {
    lo = left_shoulder(0.2, 0.4)
    mid = triangle(0.2, 0.5, 0.8)
    hi = right_shoulder(0.6, 0.8)
}
feature spot one of {corner, side}
feature angle in [-180 deg, 180 deg] circular {
    ahead = triangle(-90 deg, 0 deg, 90 deg)
    behind = trapezoid(90 deg, 150 deg, 210 deg, 270 deg)
}
feature push in [0 N, 50 N] {
    light = left_shoulder(5 N, 15 N)
    firm = gaussian(20 N, 5 N)
}
parameter size in [10 cm, 40 cm] default 20 cm
family a {
    uses: size
    corner p = (-size / 2, -size / 2)
    corner q = (size / 2, -size / 2)
    corner r = (0 cm, size / 2)
}
"""


PRELUDE_SETS = {"f": ["lo", "mid", "hi"], "spot": ["corner", "side"],
                "angle": ["ahead", "behind"], "push": ["light", "firm"]}


class GrammarFiles:
    """Seeded random rule files; `file(rng)` is deterministic in the generator's state."""

    def __init__(self, grammar: Path = GRAMMAR):
        rules, terminals = _compiled(grammar)
        self.rules = rules
        self.literal = terminals
        self.cost = _termination_costs(rules)
        self._careful = False  # inside a careful agent: hooks almost always

    def file(self, rng: random.Random) -> str:
        """One rule file: maybe the prelude, then a few grammar-derived top-level items; or,
        a quarter of the time, the prelude and one careful agent (most of those check clean
        and go on to the linter)."""
        if rng.random() < 0.25:
            self._careful = True
            try:
                return PRELUDE + "\n" + self._careful_agent(rng) + "\n"
            finally:
                self._careful = False
        parts = [PRELUDE] if rng.random() < 0.5 else []
        for _ in range(rng.randint(1, 6)):
            parts.append(self._derive("_item", 0, rng, "_item") + "\n")
        return "\n".join(parts)

    def _careful_agent(self, rng: random.Random) -> str:
        """An agent of the prelude's names with every setting it needs and rules whose
        actions suit its kind; the conditions are free grammar derivations."""
        kind = rng.choice(sorted(KINDS))
        words = {"signed": "signed parameter"}.get(kind, kind)
        name = "a" if kind == "shape" else rng.choice(LABELS)
        good = {"half_life": "5 s", "threshold": "0.5", "floor": "0.3", "parameter": "size",
                "step": "1 cm", "otherwise": "level 0.5" if kind == "sensor" else "ignore"}
        items = [f"{key}: {good[key]}" for key in KINDS[kind]]
        if rng.random() < 0.5:
            items.append(f"logic: {rng.choice(LOGICS)}")
        if kind in ("parameter", "signed") and rng.random() < 0.5:
            items.append(f"reflex_level: {rng.choice(['0.3', '0.5', '0.9', '1'])}")
        for i in range(rng.randint(1, 5)):
            condition = self._derive("condition", 2, rng, "rule")
            reflex = kind in ("parameter", "signed") and rng.random() < 0.4
            if reflex:
                action = "change size by " + rng.choice(["1 cm", "-2 cm"]) + rng.choice(
                    ["", " per 10 N of push", " at most 5 cm", " per 10 N of push, at most 5 cm"])
            elif kind == "sensor":
                action = f"level {rng.choice(['0', '0.5', '1'])}"
            else:
                action = f"{rng.choice(['excite', 'inhibit', 'dampen'])} " + rng.choice(
                    ["0.1", "0.3", "1", "0.2 tune [0.1, 0.4]"])
            weight = f" weight {rng.choice(['0.5', '1'])}" if not reflex and rng.random() < 0.2 \
                else ""
            items.append(f"{'reflex' if reflex else 'rule'} r{i}: when {condition} then "
                         f"{action}{weight}")
        body = "\n    ".join(items)
        return f"{words} agent {name} {{\n    {body}\n}}"

    # ---- derivation ----------------------------------------------------------------------
    def _derive(self, symbol: str, depth: int, rng: random.Random, context: str) -> str:
        hook = getattr(self, f"_hook_{symbol}", None)
        if hook is not None and rng.random() < (0.97 if self._careful else 0.7):
            return hook(depth, rng)
        expansion = self._choose(symbol, depth, rng)
        if not symbol.startswith("__"):  # repetition helpers speak for their parent rule
            context = symbol
        words, names = [], 0
        for part in expansion:
            if part in self.rules:
                words.append(self._derive(part, depth + 1, rng, context))
            elif part == "NAME":
                words.append(self._name(context, expansion, names, rng))
                names += 1
            else:
                words.append(self._terminal(part, rng))
        return " ".join(w for w in words if w)

    def _choose(self, symbol: str, depth: int, rng: random.Random) -> tuple[str, ...]:
        options = self.rules[symbol]
        if depth >= MAX_DEPTH:
            best = min(self._cost(e) for e in options)
            options = [e for e in options if self._cost(e) == best]
        elif symbol.startswith("__") and len(options) == 2:
            # a repetition `x*`: one more item with probability 0.55, so lists stay short
            recursive = [e for e in options if symbol in e]
            plain = [e for e in options if symbol not in e]
            if recursive and plain:
                return recursive[0] if rng.random() < 0.55 else plain[0]
        return rng.choice(options)

    def _cost(self, expansion: tuple[str, ...]) -> int:
        return max((self.cost.get(part, 0) for part in expansion), default=0)

    def _terminal(self, name: str, rng: random.Random) -> str:
        if name == "NUMBER":
            return rng.choice(NUMBERS) if rng.random() < 0.8 else f"{rng.uniform(-50, 50):.3g}"
        if name == "UNIT":
            return rng.choice(UNITS)
        if name == "STRING":
            return rng.choice(['"a doc"', '""', '"base.nudge"', '"missing.nudge"',
                               '"tab:blue"', '"../x.nudge"', '"/etc/passwd"'])
        if name == "LIMIT_SIDE":
            return rng.choice(["most", "least"])
        return self.literal[name]

    def _name(self, context: str, expansion: tuple[str, ...], index: int,
              rng: random.Random) -> str:
        pool = _pool(context, expansion, index)
        roll = rng.random()
        if roll < 0.03:
            return rng.choice(ODD)
        if roll < 0.1:
            return rng.choice(FEATURES + SETS + PARAMETERS + FAMILIES + VALUES)
        return rng.choice(pool)

    # ---- hooks: places where plain grammar choices would almost never make sense ---------
    def _hook__item(self, depth: int, rng: random.Random) -> str:
        """Agents most often: they are what reads everything else."""
        if rng.random() < 0.5:
            return self._derive("agent_decl", depth + 1, rng, "_item")
        (symbol,) = rng.choice(self.rules["_item"])  # each alternative is one declaration
        return self._derive(symbol, depth + 1, rng, "_item")

    def _hook_quantity(self, depth: int, rng: random.Random) -> str:
        """A number, usually with a unit, seldom with a tune range."""
        words = [self._terminal("NUMBER", rng)]
        if rng.random() < 0.5:
            words.append(self._terminal("UNIT", rng))
        if rng.random() < 0.05:
            words.append(self._derive("tune_range", depth + 1, rng, "quantity"))
        return " ".join(words)

    def _hook_test(self, depth: int, rng: random.Random) -> str:
        """A test of a set the prelude gives that feature, with hedges and `not` now and then."""
        feature, sets = rng.choice(sorted(PRELUDE_SETS.items()))
        negated = "not " if rng.random() < 0.2 else ""
        hedges = "" if feature == "spot" else "".join(
            rng.choice(["very ", "somewhat "]) for _ in range(rng.choice([0, 0, 0, 1, 2])))
        return f"{feature} is {negated}{hedges}{rng.choice(sets)}"

    def _hook_agent_decl(self, depth: int, rng: random.Random) -> str:
        """An agent that usually has its kind's required settings, then random items."""
        kind = rng.choice(sorted(KINDS))
        words = {"signed": "signed parameter"}.get(kind, kind)
        name = rng.choice(FAMILIES) if kind == "shape" else rng.choice(LABELS + PARAMETERS)
        items = [self._setting(key, rng) for key in KINDS[kind] if rng.random() < 0.9]
        for _ in range(rng.randint(1, 4)):
            items.append(self._derive("_agent_item", depth + 2, rng, "agent_decl"))
        rng.shuffle(items)
        body = "\n    ".join(items)
        return f"{words} agent {name} {{\n    {body}\n}}"

    def _hook_setting(self, depth: int, rng: random.Random) -> str:
        return self._setting(rng.choice(SETTING_KEYS), rng)

    def _setting(self, key: str, rng: random.Random) -> str:
        """A setting whose value is usually of the right kind for its key."""
        values = {
            "half_life": lambda: f"{rng.choice(['5', '0.5', '20', '0'])} s",
            "threshold": lambda: rng.choice(["0.5", "0.3", "1", "0.5 tune [0.2, 0.8]"]),
            "floor": lambda: rng.choice(["0.3", "0", "1.2"]),
            "reflex_level": lambda: rng.choice(["0.5", "0.9", "0"]),
            "otherwise": lambda: rng.choice(["ignore", "inhibit 0.05", "dampen 0.1",
                                             "level 0.5", "change size by 1 cm"]),
            "parameter": lambda: rng.choice(PARAMETERS),
            "step": lambda: rng.choice(["1 cm", "-1 cm", "2 deg", "0.01 m"]),
            "logic": lambda: rng.choice(LOGICS + ["fuzzy"]),
            "votes_for": lambda: rng.choice(FAMILIES),
            "publishes": lambda: rng.choice(FEATURES),
        }
        if rng.random() < 0.1:  # now and then, whatever the grammar allows
            value = self._derive(rng.choice(["quantity", "action"]), MAX_DEPTH - 3, rng,
                                 "setting")
        else:
            value = values[key]()
        return f"{key}: {value}"


def _pool(context: str, expansion: tuple[str, ...], index: int) -> list[str]:
    """Which names fit a NAME slot, by the grammar rule it stands in."""
    if context == "test":
        return FEATURES if index == 0 else SETS + VALUES
    if context == "set_decl":
        return SETS if index == 0 else SHAPES
    if context == "segment_decl":
        return SEGMENTS if index == 0 else VERTICES
    if context == "segment_ref":
        return FAMILIES if index == 0 else SEGMENTS
    if context == "setting":
        return SETTING_KEYS if index == 0 else ["ignore"] + LOGICS + PARAMETERS + FAMILIES
    if context == "primary":
        return FUNCTIONS if "LPAR" in expansion else PARAMETERS
    return {
        "logic_stmt": LOGICS, "feature_decl": FEATURES, "rate_of": FEATURES,
        "categorical_spec": VALUES, "parameter_decl": PARAMETERS, "family_decl": FAMILIES,
        "family_setting": FAMILY_KEYS, "name_list": PARAMETERS, "vertex_decl": VERTICES,
        "limit_decl": PARAMETERS, "geometry": FEATURES, "target": FAMILIES,
        "agent_decl": FAMILIES + LABELS, "rule": LABELS, "action": PARAMETERS,
        "scale": FEATURES,
    }.get(context, FEATURES + SETS + PARAMETERS)


@cache
def _compiled(grammar: Path) -> tuple[dict[str, list[tuple[str, ...]]], dict[str, str]]:
    """The grammar as lark compiles it: nonterminal -> alternatives, terminal -> literal."""
    parser = Lark(grammar.read_text(encoding="utf-8"), parser="lalr", maybe_placeholders=False)
    rules: dict[str, list[tuple[str, ...]]] = {}
    for rule in parser.rules:
        rules.setdefault(rule.origin.name, []).append(tuple(s.name for s in rule.expansion))
    literal = {t.name: t.pattern.value for t in parser.terminals
               if isinstance(t.pattern, PatternStr)}
    return rules, literal


def _termination_costs(rules: dict[str, list[tuple[str, ...]]]) -> dict[str, int]:
    """For each nonterminal, the least depth of a derivation that ends (a fixpoint)."""
    cost: dict[str, int] = {}
    changed = True
    while changed:
        changed = False
        for symbol, options in rules.items():
            for expansion in options:
                parts = [cost.get(p) if p in rules else 0 for p in expansion]
                if all(c is not None for c in parts):
                    value = 1 + max(parts, default=0)
                    if value < cost.get(symbol, 1 << 30):
                        cost[symbol] = value
                        changed = True
    return cost
