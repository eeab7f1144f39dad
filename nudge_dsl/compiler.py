"""Checked program to evaluators: what every rule of every agent makes of a batch of impulses.

An evaluator is pure: features in, per-rule activations and the confidence change out. It
keeps no confidence (that is the runtime's agent shell) so that it can be tested, explained
and benchmarked alone. The one-impulse path (`evaluate_one`) and the batch path (`evaluate`)
are generated from the same emitter and are tested to agree.

A rule whose condition reads a feature that is missing (None, NaN, or '' for crisp values)
does not fire: a disconnected virtual sensor silences the rules that need it, nothing else.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from . import ast
from .codegen import NUMPY, SCALAR, Emitter
from .evaluation import Evaluation, OneEvaluation
from .gc_pause import gc_paused
from .model import Agent, Feature, Program
from .structure import agent_key, conditions_of


class AgentCode:
    """An agent's two generated functions. Agents of one network with the same structure
    (`structure.agent_key`: copies under new names) share one: generating and compiling the
    code is most of a compile. Each function is made at its first use: the network's own
    paths (`evaluate_impulse`, `evaluate`) need neither, and 10,000 distinct agents take
    seconds to generate and compile."""

    def __init__(self, agent: Agent, features: dict[str, Feature]):
        self._agent, self._features = agent, features
        self._one = self._batch = None
        self._scalar_source = self._numpy_source = None

    @property
    def scalar_source(self) -> str:
        if self._scalar_source is None:
            self._scalar_source = _emit(self._agent, self._features, SCALAR, "_evaluate_one")
        return self._scalar_source

    @property
    def numpy_source(self) -> str:
        if self._numpy_source is None:
            self._numpy_source = _emit(self._agent, self._features, NUMPY, "_evaluate_batch")
        return self._numpy_source

    @property
    def one(self):
        if self._one is None:
            self._one = _function(self.scalar_source, "_evaluate_one", self._agent.name)
        return self._one

    @property
    def batch(self):
        if self._batch is None:
            self._batch = _function(self.numpy_source, "_evaluate_batch", self._agent.name)
        return self._batch


def _function(source: str, name: str, agent: str):
    namespace: dict = {"_np": np, "_exp": math.exp}
    exec(compile(source, f"<nudge agent {agent}>", "exec"), namespace)  # noqa: S102
    return namespace[name]


class CompiledAgent:
    """An agent's rules as two generated functions; `source` shows them for debugging."""

    def __init__(self, agent: Agent, features: dict[str, Feature], code: AgentCode | None = None):
        self.agent = agent
        self.labels = agent.rule_labels
        self.reflexes = tuple(rule for rule in agent.rules if rule.reflex is not None)
        self.reflex_parameters = tuple(rule.reflex.parameter for rule in self.reflexes)
        self._features = {name: features[name] for name in agent.reads}
        self.reads = agent.reads
        self.code = code if code is not None else AgentCode(agent, features)
        self._one = self._first_one  # the generated function, once made

    def prepare(self) -> CompiledAgent:
        """Generate the one-impulse function now. A running network calls this as it adds
        the agent, so that its first impulse pays no code generation in the loop, and a
        fault in the generated code surfaces at start, not mid-run."""
        self._one = self.code.one
        return self

    def _first_one(self, features):
        self._one = self.code.one
        return self._one(features)

    @property
    def source(self) -> str:
        return self.code.scalar_source + "\n" + self.code.numpy_source

    def evaluate_one(self, features: Mapping[str, float | str | None]) -> OneEvaluation:
        activations, delta, dampen, level, changes = self._one(features)
        return OneEvaluation(self.labels, activations, delta, dampen, level, changes)

    def evaluate(self, batch: Mapping[str, object]) -> Evaluation:
        arrays, n = _prepare(batch, self._features)
        activations, delta, dampen, level, changes = self.code.batch(arrays, n)
        return Evaluation(self.labels, activations, delta, dampen, level, changes)


class CompiledNetwork:
    """Every agent of a program, compiled once: each on its own (what the runtime's agent
    shells call, an impulse at a time), and all of them as one batch function."""

    CHUNK = 16_384  # impulses a batch is evaluated in at a time: temporaries stay this long

    def __init__(self, program: Program):
        self.program = program
        codes: dict[tuple, AgentCode] = {}  # by structure: copies of an agent share one
        self.agents = {}
        self._keys: list[int] = []
        # agents whose rules' conditions are alike (their amounts may differ), numbered: the
        # flattened network (`impulse_evaluator`) places such an agent's conditions once
        conditions: dict[tuple, int] = {}
        self._conditions: list[int] = []
        for name, agent in program.agents.items():
            key = agent_key(agent)
            code = codes.get(key)
            if code is None:
                code = codes[key] = AgentCode(agent, program.features)
            self._keys.append(id(code))  # a small stand-in for the key, cheap to hash
            self._conditions.append(conditions.setdefault(conditions_of(key), len(conditions)))
            self.agents[name] = CompiledAgent(agent, program.features, code)
        self._network = None  # the one batch function, made at the first batch
        self._impulse = None  # the flattened network, made at the first `evaluate_impulse`

    def _batch_function(self):
        if self._network is None:
            # one evaluation per structure: copies of an agent get the same arrays
            distinct: dict[int, int] = {}
            self._slot = [distinct.setdefault(id(a.code), len(distinct))
                          for a in self.agents.values()]
            firsts = {id(a.code): a.agent for a in reversed(self.agents.values())}
            agents = self._distinct = [firsts[key] for key in distinct]
            reads = dict.fromkeys(r for a in agents for r in a.reads)
            self._features = {name: self.program.features[name] for name in reads}
            source = _emit_network(agents, self.program.features, "_evaluate_network")
            namespace: dict = {"_np": np, "_exp": math.exp}
            exec(compile(source, "<nudge network>", "exec"), namespace)  # noqa: S102
            self._network = namespace["_evaluate_network"]
        return self._network

    def evaluate(self, batch: Mapping[str, object], *,
                 chunk: int | None = None) -> dict[str, Evaluation]:
        """Every agent on a batch of N impulses, in one function over chunks of `chunk`
        impulses (default CHUNK), so that the intermediate arrays never grow with N.
        Agents with the same structure (copies under other names) are evaluated once and
        share their result arrays, which are therefore read-only."""
        function = self._batch_function()
        arrays, n = _prepare(batch, self._features)
        step = chunk or self.CHUNK
        # each structure's results, written chunk by chunk into arrays made once: tables
        # as rules x impulses (the fast way for the code to write them), seen transposed
        shapes = [(len(a.rules), len(self.agents[a.name].reflexes)) for a in self._distinct]
        tables = [(np.empty((r, n)), np.empty((c, n))) for r, c in shapes]
        columns: list[list[np.ndarray | None]] = [[None, None, None] for _ in shapes]
        for i in range(0, max(n, 1), step):
            m = min(step, n - i)
            part = function({k: v[i:i + m] for k, v in arrays.items()}, m,
                            [(a[:, i:i + m], c[:, i:i + m]) for a, c in tables])
            for k, (_, delta, dampen, level, _) in enumerate(part):
                for j, value in enumerate((delta, dampen, level)):
                    if value is None:
                        continue
                    if columns[k][j] is None:
                        columns[k][j] = np.empty(n)
                    columns[k][j][i:i + m] = value
        results = []
        for (acts, changes), (delta, dampen, level) in zip(tables, columns, strict=True):
            fields = (acts.T, delta, dampen, level, changes.T)
            for array in fields:
                if array is not None:
                    array.flags.writeable = False
            results.append(fields)
        return {name: Evaluation(agent.labels, *results[slot])
                for (name, agent), slot in zip(self.agents.items(), self._slot, strict=True)}

    def evaluate_one(self, features: Mapping[str, object]) -> dict[str, OneEvaluation]:
        return {name: agent.evaluate_one(features) for name, agent in self.agents.items()}

    def impulse_evaluator(self):
        """The network flattened into arrays (`impulse.NetworkEvaluator`), built once."""
        if self._impulse is None:
            from .impulse import NetworkEvaluator  # it builds on this module's results

            with gc_paused():
                self._impulse = NetworkEvaluator(
                    [self.program.agents[name] for name in self.agents],
                    self.program.features, self._keys, self._conditions)
        return self._impulse

    def evaluate_impulse(self, features: Mapping[str, object]):
        """One impulse through every agent at once, as arrays (`impulse.NetworkImpulse`):
        the same results as every agent's `evaluate_one`, without a call per agent."""
        return self.impulse_evaluator()(features)


def compile_program(program: Program) -> CompiledNetwork:
    with gc_paused():
        return CompiledNetwork(program)


def condition_function(condition: ast.Condition, features: dict[str, Feature], logic: str):
    """A numpy function of a feature batch for one condition (used by the linter)."""
    emitter = Emitter(NUMPY, features)
    result = emitter.condition(condition, logic)
    source = emitter.source("def _condition(f):", result)
    namespace: dict = {"_np": np}
    exec(compile(source, "<nudge condition>", "exec"), namespace)  # noqa: S102
    return namespace["_condition"]


def _prepare(batch: Mapping[str, object], features: dict[str, Feature]):
    """Arrays of one length N for the features the agent reads; missing ones are filled."""
    n = None
    for value in batch.values():
        n = np.shape(value)[0] if np.ndim(value) else 1
        break
    if n is None:
        raise ValueError("an empty batch: give at least one feature array")
    arrays: dict[str, np.ndarray] = {}
    for name, feature in features.items():
        raw = batch.get(name)
        if feature.categorical:
            if raw is None:
                arrays[name] = np.full(n, "", dtype="U1")
            else:
                array = np.atleast_1d(np.asarray(raw))
                if array.dtype.kind not in "US":
                    array = np.array(["" if v is None else str(v) for v in array])
                arrays[name] = array
        else:
            arrays[name] = (np.full(n, np.nan) if raw is None
                            else np.atleast_1d(np.asarray(raw, dtype=float)))
        if arrays[name].shape != (n,):
            raise ValueError(f"feature '{name}' has shape {arrays[name].shape}; expected ({n},)")
    return arrays, n


def _emit(agent: Agent, features: dict[str, Feature], dialect: str, name: str) -> str:
    """One agent's function in either dialect."""
    em = Emitter(dialect, features)
    header = f"def {name}(f):" if dialect == SCALAR else f"def {name}(f, n):"
    return em.source(header, _emit_agent(agent, em))


def _emit_network(agents: list[Agent], features: dict[str, Feature], name: str) -> str:
    """Every agent's batch evaluation in one numpy function, with one emitter: a membership
    that several agents read (`radial_angle is inward`) is computed once for all of them.
    Each agent's statements are the same as in its own function, so the results are too."""
    em = Emitter(NUMPY, features)
    results = [_emit_agent(agent, em, f"out[{k}]") for k, agent in enumerate(agents)]
    return em.source(f"def {name}(f, n, out):",
                     "(" + "".join(f"({r}), " for r in results) + ")")


def _emit_agent(agent: Agent, em: Emitter, out: str | None = None) -> str:
    """The body shared by both dialects: rules, then confidence change, level and reflexes;
    returns the expression of the agent's results. `out` (numpy): the expression of a pair
    of arrays (rules x impulses, reflexes x impulses) that the activations and the changes
    are written into, rather than into new ones."""
    scalar = em.dialect == SCALAR
    into = ["", ""] if out is None else [f", out={out}[0]", f", out={out}[1]"]
    acts = []
    for rule in agent.rules:
        value = em.condition(rule.condition, agent.logic)
        ok = em.all_present(rule.features)
        acts.append(em.local(f"({value} if {ok} else 0.0)" if scalar
                             else f"_np.where({ok}, {value}, 0.0)"))
    zero = "0.0" if scalar else "_np.zeros(n)"
    if not acts:  # an agent without rules: only its `otherwise` acts ("(,)" is no tuple)
        stack = "()" if scalar else "_np.zeros((n, 0))"
    else:  # (numpy: rules stacked as rows, then seen as columns; twice as fast as axis=1)
        stack = (f"({', '.join(acts)},)" if scalar else
                 f"_np.stack([{', '.join(acts)}]{into[0]}).T")
    activations = em.local(stack, share=scalar)
    if scalar:
        fired = em.local(" or ".join(f"{a} > 0.0" for a in acts) or "False")
    else:  # an `|` per rule: a tenth of `(activations > 0.0).any(axis=1)`
        fired = em.local(" | ".join(f"({a} > 0.0)" for a in acts) or "_np.zeros(n, dtype=bool)")

    def weighted(verbs: tuple[str, ...], signs: dict[str, float]) -> str:
        terms = [f"{signs[r.verb] * r.amount * r.weight!r} * {a}"
                 for r, a in zip(agent.rules, acts, strict=True) if r.verb in verbs]
        # (numpy: never shared, so that `delta` and `dampen` with the same terms are two
        # arrays, not one that a caller writing into one would change in both)
        return em.local(" + ".join(terms), share=scalar) if terms else em.local(zero,
                                                                              share=scalar)

    other = agent.otherwise
    sign = {"excite": 1.0, "inhibit": -1.0, "dampen": 1.0}
    delta = weighted(("excite", "inhibit"), sign)
    dampen = weighted(("dampen",), sign)
    if other.verb in ("excite", "inhibit", "dampen"):
        target = delta if other.verb != "dampen" else dampen
        fallback = f"{sign[other.verb] * other.amount!r}"
        chosen = em.local(f"{target} if {fired} else {fallback}" if scalar
                          else f"_np.where({fired}, {target}, {fallback})")
        if other.verb == "dampen":
            dampen = chosen
        else:
            delta = chosen
    level = "None"
    if agent.kind == "sensor":
        num = weighted(("level",), {"level": 1.0})
        den_terms = [f"{r.weight!r} * {a}" for r, a in zip(agent.rules, acts, strict=True)
                     if r.verb == "level"]
        den = em.local(" + ".join(den_terms) if den_terms else zero, share=scalar)
        default = f"{other.amount!r}"
        level = em.local(f"({num} / {den} if {den} > 0.0 else {default})" if scalar else
                         f"_np.where({den} > 0.0, {num} / _np.where({den} > 0.0, {den}, 1.0), "
                         f"{default})")
    changes = []
    for rule, act in zip(agent.rules, acts, strict=True):
        if rule.reflex is None:
            continue
        reflex = rule.reflex
        amount = f"{reflex.by!r}"
        if reflex.per_feature is not None:
            x = em.value(reflex.per_feature)
            amount = f"{reflex.by / reflex.per!r} * {x}"
        if reflex.at_most is not None:
            amount = (f"max({-reflex.at_most!r}, min({reflex.at_most!r}, {amount}))" if scalar
                      else f"_np.clip({amount}, {-reflex.at_most!r}, {reflex.at_most!r})")
        level_cut = f"{agent.reflex_level!r}"
        changes.append(em.local(f"({amount} if {act} >= {level_cut} else 0.0)" if scalar else
                                f"_np.where({act} >= {level_cut}, {amount}, 0.0)"))
    if scalar:
        change_tuple = f"({', '.join(changes)},)" if changes else "()"
    else:
        change_tuple = (f"_np.stack([{', '.join(changes)}]{into[1]}).T" if changes
                        else "_np.zeros((n, 0))")
    return f"{activations}, {delta}, {dampen}, {level}, {change_tuple}"
