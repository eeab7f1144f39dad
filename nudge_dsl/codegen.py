"""Python source for an agent's rules, in two dialects: plain floats and numpy arrays.

Why generate code: one impulse is evaluated by about a dozen agents within a scheduler tick,
and walking a syntax tree per impulse, or calling numpy on arrays of length one, costs tens of
microseconds per agent. Emitting straight-line Python once per program gives the one-impulse
path plain float arithmetic, and the batch path a handful of whole-array numpy calls per rule.
Both dialects come from the same emitter, so they cannot drift apart.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from . import ast
from .fuzzy import HEDGES, Membership
from .model import Feature

SCALAR = "scalar"
NUMPY = "numpy"


@dataclass
class Emitter:
    """Collects statements; every sub-expression gets its own local, computed once: the
    code is in single assignment and its expressions are pure, so an expression written
    again (the same hedge, `not` or conjunction in another rule) is the local it made first.
    Only new arrays that are handed out (zeros, stacks) are never shared."""

    dialect: str
    features: dict[str, Feature]
    lines: list[str] = field(default_factory=list)
    _names: dict[str, str] = field(default_factory=dict)
    _count: int = 0

    def local(self, expression: str, key: str | None = None, *, share: bool = True) -> str:
        if key is None and share:
            key = "=" + expression
        if key is not None and key in self._names:
            return self._names[key]
        self._count += 1
        name = f"v{self._count}"
        self.lines.append(f"{name} = {expression}")
        if key is not None:
            self._names[key] = name
        return name

    # ---- inputs --------------------------------------------------------------------------
    def value(self, feature: str) -> str:
        """The local holding a feature's raw value (None/NaN/'' when disconnected)."""
        return self.local(f"f.get({feature!r})", key=f"value:{feature}")

    def present(self, feature: str) -> str:
        x = self.value(feature)
        if self.dialect == SCALAR:
            if self.features[feature].categorical:
                check = f"({x} is not None and {x} != '')"
            else:
                check = f"({x} is not None and {x} == {x})"
        elif self.features[feature].categorical:
            check = f"({x} != '')"
        else:
            check = f"~_np.isnan({x})"
        return self.local(check, key=f"present:{feature}")

    # ---- memberships -----------------------------------------------------------------------
    def membership(self, feature: str, set_name: str) -> str:
        key = f"mu:{feature}:{set_name}"
        if key in self._names:
            return self._names[key]
        spec = self.features[feature]
        x = self.value(feature)
        if spec.categorical:
            if self.dialect == SCALAR:
                return self.local(f"(1.0 if {x} == {set_name!r} else 0.0)", key)
            return self.local(f"({x} == {set_name!r}).astype(float)", key)
        membership = spec.sets[set_name].membership
        w = self._wrapped(feature, x, membership)
        expression = self._shape(w, membership)
        if self.dialect == SCALAR:
            expression = f"({expression} if {self.present(feature)} else 0.0)"
        return self.local(expression, key)

    def _wrapped(self, feature: str, x: str, m: Membership) -> str:
        """The input brought into the turn centred on the set (circular features only)."""
        if m.period is None:
            return x
        c, p, h = m.centre, m.period, m.period / 2.0
        if self.dialect == SCALAR:
            present = self.present(feature)
            return self.local(f"(({x} + {h - c!r}) % {p!r} + {c - h!r}) if {present} else 0.0")
        # numpy's mod is fmod, then the period added to a negative remainder and -0.0 made
        # 0.0; written out, that is the same floats bit for bit at a third of the cost.
        # Adding a zero changes no value here (only -0.0, which the modulo maps to 0.0
        # anyway), so a set centred on the period's middle skips two whole-array additions.
        shifted = x if h - c == 0.0 else f"{x} + {h - c!r}"
        rest = self.local(f"_np.fmod({shifted}, {p!r})")
        wrapped = f"{rest} + _np.where({rest} < 0.0, {p!r}, 0.0)"
        return self.local(wrapped if c - h == 0.0 else f"{wrapped} + {c - h!r}")

    def _shape(self, w: str, m: Membership) -> str:
        scalar = self.dialect == SCALAR
        if m.shape == "gaussian":
            mean, sigma = m.params
            exp = "_exp" if scalar else "_np.exp"
            return f"{exp}(-0.5 * (({w} - {mean!r}) * {1.0 / sigma!r}) ** 2)"
        a, b, c, d = m.params
        edges = [e for e in (self._edge(w, a, b, True), self._edge(w, c, d, False)) if e]
        if not edges:
            return "1.0" if scalar else f"_np.ones_like({w})"
        if scalar:
            return f"max(0.0, min(1.0, {', '.join(edges)}))"
        inner = edges[0] if len(edges) == 1 else f"_np.minimum({edges[0]}, {edges[1]})"
        return f"_np.clip({inner}, 0.0, 1.0)"

    def _edge(self, w: str, start: float, end: float, rising: bool) -> str | None:
        if (rising and math.isinf(start)) or (not rising and math.isinf(end)):
            return None
        if start == end:
            op = ">=" if rising else "<="
            if self.dialect == SCALAR:
                return f"(1.0 if {w} {op} {start!r} else 0.0)"
            return f"_np.where({w} {op} {start!r}, 1.0, 0.0)"
        slope = 1.0 / (end - start)
        return f"({w} - {start!r}) * {slope!r}" if rising else f"({end!r} - {w}) * {slope!r}"

    # ---- conditions --------------------------------------------------------------------------
    def condition(self, node: ast.Condition, logic: str) -> str:
        if isinstance(node, ast.Test):
            mu = self.membership(node.feature.text, node.set.text)
            if not self.features[node.feature.text].categorical:
                for hedge in reversed(node.hedges):
                    power = HEDGES[hedge.text]
                    mu = self.local(f"{mu} * {mu}" if power == 2.0 else f"{mu} ** {power!r}")
            return self.local(f"1.0 - {mu}") if node.negated else mu
        if isinstance(node, ast.Not):
            return self.local(f"1.0 - {self.condition(node.operand, logic)}")
        parts = [self.condition(operand, logic) for operand in node.operands]
        conjunction = isinstance(node, ast.And)
        if logic == "min_max":
            if self.dialect == SCALAR:
                return self.local(f"{'min' if conjunction else 'max'}({', '.join(parts)})")
            fold = "_np.minimum" if conjunction else "_np.maximum"
            result = parts[0]
            for part in parts[1:]:
                result = self.local(f"{fold}({result}, {part})")
            return result
        result = parts[0]
        for part in parts[1:]:
            if conjunction:
                result = self.local(f"{result} * {part}")
            else:
                result = self.local(f"{result} + {part} - {result} * {part}")
        return result

    def all_present(self, features: tuple[str, ...]) -> str:
        checks = [self.present(name) for name in features]
        if not checks:
            return "True"
        joiner = " and " if self.dialect == SCALAR else " & "
        return self.local(joiner.join(checks), key="present:" + ",".join(features))

    def source(self, header: str, result: str) -> str:
        body = "\n".join(f"    {line}" for line in self.lines) or "    pass"
        return f"{header}\n{body}\n    return {result}\n"
