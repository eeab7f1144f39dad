"""One impulse through the whole network at once: every rule of every agent as arrays.

Why: the agents' own functions (`CompiledAgent.evaluate_one`) cost about a microsecond per
rule, so a network of 10,000 agents (77,000 rules) takes a hundred milliseconds per impulse
agent by agent. Here the network is flattened once into index arrays:

- leaves: every distinct test (`x is not very near`) of the network, computed by one
  generated scalar function with the same emitter as the agents' own code, so the leaves
  are the same floats (memberships are shared: features and their sets are global);
- conditions: the distinct `not`/`and`/`or` nodes (equal sub-trees are one node), evaluated
  height by height with numpy: min/max by `reduceat`, the product logic's folds operand by
  operand in the written order, since a product of floats depends on its order;
- per agent: the weighted sums of the confidence change, the dampening and a sensor's level,
  again term by term in rule order (agents sorted by their number of terms, so that each
  step is one slice), then `otherwise` and the reflexes.

Every step is the operation the generated scalar code does, on the same floats, so the
results equal `evaluate_one`'s, signed zeros and infinite inputs included
(tests/dsl/test_dsl_impulse.py). One case differs: an infinite value of a circular feature
makes a gaussian set's membership NaN, and Python's `min`/`max` then depend on the order of
their operands while numpy's propagate the NaN.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from . import ast
from .codegen import SCALAR, Emitter
from .evaluation import OneEvaluation
from .model import Agent, Feature
from .structure import condition_key

_NOT, _MIN, _MAX, _PROD, _PSUM = range(5)
_SIGN = {"excite": 1.0, "inhibit": -1.0, "dampen": 1.0, "level": 1.0}


@dataclass(frozen=True, slots=True)
class NetworkImpulse:
    """Every agent's results for one impulse, as flat arrays (agents in network order);
    `result["rectangle"]` gives one agent's as `evaluate_one` would."""

    names: tuple[str, ...]
    index: Mapping[str, int]
    labels: tuple[tuple[str, ...], ...]
    activations: np.ndarray  # (R,) every rule's activation, agent after agent
    rule_offsets: np.ndarray  # (A + 1,) agent i's rules are activations[o[i]:o[i + 1]]
    delta: np.ndarray  # (A,)
    dampen: np.ndarray  # (A,)
    level: np.ndarray  # (A,) NaN for agents that are not sensors
    sensor: np.ndarray  # (A,) bool
    changes: np.ndarray  # (K,) every reflex's change, agent after agent
    change_offsets: np.ndarray  # (A + 1,)

    def __getitem__(self, name: str) -> OneEvaluation:
        i = self.index[name]
        r0, r1 = self.rule_offsets[i], self.rule_offsets[i + 1]
        c0, c1 = self.change_offsets[i], self.change_offsets[i + 1]
        return OneEvaluation(
            self.labels[i], tuple(self.activations[r0:r1].tolist()), float(self.delta[i]),
            float(self.dampen[i]), float(self.level[i]) if self.sensor[i] else None,
            tuple(self.changes[c0:c1].tolist()))

    def __len__(self) -> int:
        return len(self.names)


class _Folds:
    """Left folds in the written order, one per node (the product logic's `and` and `or`,
    whose floats depend on the order): nodes sorted by their number of operands, operand j
    of every node that has one is combined in one slice."""

    def __init__(self, groups: list[list[int]]):
        counts = np.array([len(g) for g in groups], dtype=np.intp)
        self.order = np.argsort(-counts, kind="stable")
        sorted_counts = counts[self.order]
        self.size = len(groups)
        self.steps: list[tuple[int, np.ndarray]] = []  # (slots with a j-th term, their terms)
        for j in range(int(sorted_counts.max(initial=0))):
            k = int(np.count_nonzero(sorted_counts > j))
            self.steps.append((k, np.array([groups[s][j] for s in self.order[:k]],
                                           dtype=np.intp)))
        self.inverse = np.empty(len(groups), dtype=np.intp)
        self.inverse[self.order] = np.arange(len(groups))

    def fold(self, values: np.ndarray, combine, empty: float = 0.0) -> np.ndarray:
        """combine(...combine(v[t0], v[t1])..., v[tn]) per slot; `empty` for slots without."""
        acc = np.full(self.size, empty)
        for j, (k, terms) in enumerate(self.steps):
            acc[:k] = values[terms] if j == 0 else combine(acc[:k], values[terms])
        return acc[self.inverse]


class _WeightedSums:
    """Per agent, c1 * a1 + c2 * a2 + ... over its terms in rule order, as the generated code
    adds them: agents sorted by their number of terms, term j of all that have one is one
    gather, one product and one in-place sum over a slice; agents without terms get 0.0."""

    def __init__(self, groups: list[list[tuple[int, float]]]):
        self.size = len(groups)
        having = np.array([i for i, g in enumerate(groups) if g], dtype=np.intp)
        counts = np.array([len(groups[i]) for i in having], dtype=np.intp)
        order = np.argsort(-counts, kind="stable")
        self.slots = having[order]  # acc[m] is agent slots[m]'s sum
        counts = counts[order]
        self.steps: list[tuple[int, np.ndarray, np.ndarray]] = []
        for j in range(int(counts.max(initial=0))):
            k = int(np.count_nonzero(counts > j))
            terms = [groups[agent][j] for agent in self.slots[:k]]
            self.steps.append((k, np.array([t[0] for t in terms], dtype=np.intp),
                               np.array([t[1] for t in terms], dtype=float)))

    def __call__(self, acts: np.ndarray) -> np.ndarray:
        out = np.zeros(self.size)
        if self.steps:
            _, rules, coefs = self.steps[0]
            acc = coefs * acts[rules]
            for k, rules, coefs in self.steps[1:]:
                acc[:k] += coefs * acts[rules]
            out[self.slots] = acc
        return out


class NetworkEvaluator:
    """The flattened network; `__call__(features)` is one impulse through every agent."""

    def __init__(self, agents: list[Agent], features: dict[str, Feature],
                 keys: list[object] | None = None, conditions: list[int] | None = None):
        """`keys`: for each agent, a stand-in for its `structure.agent_key`, if known;
        agents with the same key have the same rules, which are then flattened once.
        `conditions`: for each agent, a stand-in for its rules' `structure.condition_key`s
        (with its logic), if known: agents alike in those have their conditions placed
        once (their amounts may differ)."""
        self.names = tuple(a.name for a in agents)
        self.index = {name: i for i, name in enumerate(self.names)}
        self.labels = tuple(a.rule_labels for a in agents)
        em = Emitter(SCALAR, features)
        leaves: dict[tuple, int] = {}  # test key -> slot in the scalar function's output
        outputs: list[str] = []
        oks: dict[tuple[str, ...], int] = {}
        values: dict[str, int] = {}
        nodes: dict[tuple, int] = {}  # condition key -> node id (leaves first, then inner)
        inner: list[tuple[int, tuple[int, ...]]] = []  # (op, children) of inner nodes
        heights: list[int] = []  # of inner nodes (leaves are 0)

        def node(cond: ast.Condition, logic: str) -> tuple[int, int]:
            """(node id, height); leaves are numbered later, so inner ids are offset."""
            key = condition_key(cond, logic)
            found = nodes.get(key)
            if found is not None:
                return found
            if isinstance(cond, ast.Test):
                slot = leaves.get(key)
                if slot is None:
                    slot = leaves[key] = len(outputs)
                    outputs.append(em.condition(cond, logic))
                found = (-1 - slot, 0)  # a leaf: negative until inner nodes are placed
            else:
                children = ([node(cond.operand, logic)] if isinstance(cond, ast.Not)
                            else [node(o, logic) for o in cond.operands])
                if isinstance(cond, ast.Not):
                    op = _NOT
                elif isinstance(cond, ast.And):
                    op = _MIN if logic == "min_max" else _PROD
                else:
                    op = _MAX if logic == "min_max" else _PSUM
                inner.append((op, tuple(c for c, _ in children)))
                found = (len(inner) - 1, 1 + max(h for _, h in children))
                heights.append(found[1])
            nodes[key] = found
            return found

        rules = []  # (node, ok slot) per rule
        flattened: dict[object, list[tuple[int, int]]] = {}  # by agent key
        placed: dict[int, list[int]] = {}  # by `conditions`: each rule's condition node
        for agent, agent_key, alike in zip(agents, keys or [None] * len(agents),
                                           conditions or [None] * len(agents), strict=True):
            done = flattened.get(agent_key) if agent_key is not None else None
            if done is not None:
                rules.extend(done)
                continue
            mine = []
            known = placed.get(alike) if alike is not None else None
            for j, rule in enumerate(agent.rules):
                n = known[j] if known is not None else node(rule.condition, agent.logic)[0]
                ok = oks.get(rule.features)
                if ok is None:
                    ok = oks[rule.features] = len(outputs)
                    outputs.append(em.all_present(rule.features))
                mine.append((n, ok))
                if rule.reflex is not None and rule.reflex.per_feature is not None:
                    name = rule.reflex.per_feature
                    if name not in values:
                        values[name] = len(outputs)
                        x = em.value(name)
                        outputs.append(f"({x} if {x} is not None else _nan)")
            rules.extend(mine)
            if agent_key is not None:
                flattened[agent_key] = mine
            if alike is not None and known is None:
                placed[alike] = [n for n, _ in mine]
        self._source = em.source("def _leaves(f):", "(" + "".join(f"{o}, " for o in outputs)
                                 + ")")
        namespace: dict = {"_exp": math.exp, "_nan": math.nan}
        exec(compile(self._source, "<nudge network leaves>", "exec"), namespace)  # noqa: S102
        self._leaves = namespace["_leaves"]
        self._n_out = len(outputs)

        # inner node ids come after the scalar outputs in one value array
        def place(n: int) -> int:
            return -1 - n if n < 0 else self._n_out + n

        self._levels = []
        by_level: dict[tuple[int, int], list[int]] = {}
        for n, (op, _) in enumerate(inner):
            by_level.setdefault((heights[n], op), []).append(n)
        for (_, op), members in sorted(by_level.items()):
            targets = np.array([place(n) for n in members], dtype=np.intp)
            kids = [[place(c) for c in inner[n][1]] for n in members]
            if op == _NOT:
                self._levels.append((op, targets, np.array([k[0] for k in kids]), None))
            elif op in (_MIN, _MAX):
                flat = np.array([c for k in kids for c in k], dtype=np.intp)
                starts = np.cumsum([0] + [len(k) for k in kids[:-1]], dtype=np.intp)
                self._levels.append((op, targets, flat, starts))
            else:
                self._levels.append((op, targets, _Folds(kids), None))
        self._size = self._n_out + len(inner)

        # rules: distinct (condition, presence) pairs, then one gather
        pairs: dict[tuple[int, int], int] = {}
        rule_pair = np.array([pairs.setdefault((place(n), ok), len(pairs)) for n, ok in rules],
                             dtype=np.intp)
        self._rule_pair = rule_pair
        self._pair_node = np.array([p[0] for p in pairs], dtype=np.intp)
        self._pair_ok = np.array([p[1] for p in pairs], dtype=np.intp)
        counts = [len(a.rules) for a in agents]
        self.rule_offsets = np.cumsum([0] + counts, dtype=np.intp)
        self._has_rules = np.array(counts, dtype=np.intp) > 0
        self._starts = self.rule_offsets[:-1][self._has_rules]

        # confidence change, dampening, level: terms in rule order, per agent
        def terms(verbs: tuple[str, ...], coefficient) -> _WeightedSums:
            """Sums over the distinct rules' values (`pair`): a small array to gather from."""
            groups = []
            for agent, offset in zip(agents, self.rule_offsets, strict=False):
                groups.append([(int(rule_pair[int(offset) + j]), coefficient(rule))
                               for j, rule in enumerate(agent.rules) if rule.verb in verbs])
            return _WeightedSums(groups)

        self._delta = terms(("excite", "inhibit"), lambda r: _SIGN[r.verb] * r.amount * r.weight)
        self._dampen = terms(("dampen",), lambda r: _SIGN[r.verb] * r.amount * r.weight)
        self.sensor = np.array([a.kind == "sensor" for a in agents], dtype=bool)
        self._num = terms(("level",), lambda r: _SIGN[r.verb] * r.amount * r.weight)
        self._den = terms(("level",), lambda r: r.weight)
        other = [a.otherwise for a in agents]
        self._delta_other = np.array([o.verb in ("excite", "inhibit") for o in other])
        self._dampen_other = np.array([o.verb == "dampen" for o in other])
        self._fallback = np.array([_SIGN.get(o.verb, 1.0) * o.amount for o in other])
        self._level_default = np.array([o.amount for o in other])

        # reflexes
        reflex_rows = []
        change_counts = []
        for agent, offset in zip(agents, self.rule_offsets, strict=False):
            mine = 0
            for j, rule in enumerate(agent.rules):
                if rule.reflex is None:
                    continue
                r = rule.reflex
                mine += 1
                scaled = r.per_feature is not None
                reflex_rows.append((
                    int(offset) + j, agent.reflex_level, scaled,
                    values[r.per_feature] if scaled else 0,
                    r.by / r.per if scaled else r.by,
                    -r.at_most if r.at_most is not None else -math.inf,
                    r.at_most if r.at_most is not None else math.inf))
            change_counts.append(mine)
        self.change_offsets = np.cumsum([0] + change_counts, dtype=np.intp)
        columns = list(zip(*reflex_rows, strict=True)) if reflex_rows else [()] * 7
        self._reflex_pair = rule_pair[np.array(columns[0], dtype=np.intp)]
        self._reflex_cut = np.array(columns[1], dtype=float)
        self._reflex_scaled = np.array(columns[2], dtype=bool)
        self._reflex_x = np.array(columns[3], dtype=np.intp)
        self._reflex_by = np.array(columns[4], dtype=float)
        self._reflex_low = np.array(columns[5], dtype=float)
        self._reflex_high = np.array(columns[6], dtype=float)
        self._reflex_bounded = np.isfinite(self._reflex_high)
        self._any_scaled = bool(self._reflex_scaled.any())

    @property
    def source(self) -> str:
        """The generated leaf function, for debugging."""
        return self._source

    def __call__(self, features: Mapping[str, object]) -> NetworkImpulse:
        v = np.empty(self._size)
        v[:self._n_out] = self._leaves(features)
        for op, targets, a, b in self._levels:
            if op == _NOT:
                v[targets] = 1.0 - v[a]
            elif op == _MIN:
                v[targets] = np.minimum.reduceat(v[a], b)
            elif op == _MAX:
                v[targets] = np.maximum.reduceat(v[a], b)
            elif op == _PROD:
                v[targets] = a.fold(v, np.multiply)
            else:
                v[targets] = a.fold(v, _probabilistic_sum)
        pair = np.where(v[self._pair_ok] != 0.0, v[self._pair_node], 0.0)
        acts = pair[self._rule_pair]
        fired = np.zeros(len(self.names), dtype=bool)
        if len(self._starts):
            fired[self._has_rules] = np.maximum.reduceat(acts, self._starts) > 0.0
        delta = self._delta(pair)
        delta = np.where(self._delta_other & ~fired, self._fallback, delta)
        dampen = self._dampen(pair)
        dampen = np.where(self._dampen_other & ~fired, self._fallback, dampen)
        num, den = self._num(pair), self._den(pair)
        positive = den > 0.0
        level = np.where(positive, num / np.where(positive, den, 1.0), self._level_default)
        level = np.where(self.sensor, level, np.nan)
        amount = self._reflex_by
        if self._any_scaled:
            with np.errstate(invalid="ignore"):  # `by 0` times an infinite feature: NaN
                amount = np.where(self._reflex_scaled, self._reflex_by * v[self._reflex_x],
                                  amount)
        # `at most m` as the agents' code has it, Python's max(-m, min(m, amount)): a NaN
        # amount becomes +m there, where numpy's minimum and maximum would keep the NaN
        capped = np.where(amount < self._reflex_high, amount, self._reflex_high)
        capped = np.where(capped > self._reflex_low, capped, self._reflex_low)
        amount = np.where(self._reflex_bounded, capped, amount)
        changes = np.where(pair[self._reflex_pair] >= self._reflex_cut, amount, 0.0)
        return NetworkImpulse(self.names, self.index, self.labels, acts, self.rule_offsets,
                              delta, dampen, level, self.sensor, changes, self.change_offsets)


def _probabilistic_sum(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a + b - a * b
