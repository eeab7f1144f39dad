"""The generic agent shell: one class runs any compiled agent of a rule file.

An agent holds one hypothesis and a confidence in it. Each tick it lets the confidence decay
(exponentially, with the rule file's half-life), looks on the blackboard for an impulse it
has not seen, evaluates its rules on the impulse's features (plus any blackboard values the
rules read, such as `confusion`), adds the weighted change, and then acts as its kind says:

- a shape voter votes through the blackboard (paper, sections 4.1 and 4.7): above its
  threshold it posts itself as best runner-up when it beats the posted value (and keeps its
  own post fresh, so decay shows); the token holder compares the runner-up with its own
  confidence, which never falls below its floor, and passes the token when beaten; it
  renews a lease on the token every tick, and when the lease lapses (the holder was
  removed, faulted or stopped running) the posted runner-up takes the token itself;
- a parameter agent asks carttraj for one step when its confidence crosses the threshold,
  then starts again from zero; a signed one does the same at -threshold with a step down;
- reflex rules ask for their change at once, bypassing the vote;
- a sensor agent publishes the level its rules compute from blackboard values, every tick.

Agents never hold a reference to another agent; every exchange is a blackboard key.
"""

from __future__ import annotations

import math

from nudge.dsl import CompiledAgent, OneEvaluation
from nudge.dsl.model import Feature

from . import keys
from .blackboard import Blackboard
from .records import ChangeRequests, ImpulseRecord, ParameterChange, RunnerUp

RATE_TIME_CONSTANT = 0.25  # [s] smoothing of `rate of` features
# [s] the token holder's final comparison waits this long after an impulse is posted, so that
# every voter (each at its own rate, tens of Hz) has taken it in and posted: otherwise the
# first contender to tick could take the token before a stronger one has answered.
ARBITRATION_SETTLE = 0.1
# [s] how long the token stays with a holder that no longer renews its lease: several of its
# ticks (tens of Hz), so that scheduling jitter never takes it away from a live holder.
TOKEN_LEASE = 0.25


class AgentShell:
    """What every kind shares: the blackboard client, features, decay, reflexes."""

    def __init__(self, compiled: CompiledAgent, board: Blackboard,
                 features: dict[str, Feature], *, period: float, phase: float = 0.0):
        self.compiled = compiled
        self.spec = compiled.agent
        self.name = self.spec.name
        self.period = period
        self.phase = phase
        self.confidence = 0.0
        self._t = None  # time of the last tick
        self._seen_impulse = 0
        self._rates = {name: _Rate() for name in compiled.reads
                       if features[name].rate_of is not None}
        self._rate_sources = {name: features[name].rate_of for name in self._rates}
        self._blackboard_inputs = tuple(dict.fromkeys(
            [n for n in compiled.reads if n not in self._rates] + list(
                self._rate_sources.values())))
        self._changes: list[ParameterChange] = []
        self._seq = 0
        self.client = board.client(
            self.name, reads=self.reads(), writes=self.writes())

    def reads(self) -> list[str]:
        return [keys.IMPULSE, *self._blackboard_inputs]

    def writes(self) -> list[str]:
        return [keys.confidence(self.name), keys.request(self.name)]

    # ---- one tick ---------------------------------------------------------------------------
    def tick(self, t: float) -> None:
        self._decay(t)
        record: ImpulseRecord | None = self.client.get(keys.IMPULSE)
        fresh = record is not None and record.index != self._seen_impulse
        # Blackboard inputs are read only for a new impulse, unless a `rate of` feature must
        # be followed every tick: most ticks of a perception agent are decay alone.
        if fresh and not self.applies():
            self._seen_impulse, fresh = record.index, False
        values = self._blackboard_values(t) if fresh or self._rates else {}
        if fresh:
            self._seen_impulse = record.index
            features = {**values, **record.features}
            self._consider(t, record, self.compiled.evaluate_one(features))
        self.act(t)
        self.client.set(keys.confidence(self.name), self.confidence)

    def _decay(self, t: float) -> None:
        if self._t is not None and self.spec.half_life:
            self.confidence *= 0.5 ** ((t - self._t) / self.spec.half_life)
        self._t = t

    def _blackboard_values(self, t: float) -> dict[str, object]:
        values = {name: self.client.get(name) for name in self._blackboard_inputs}
        for name, rate in self._rates.items():
            values[name] = rate.update(t, values.get(self._rate_sources[name]))
        return values

    def _consider(self, t: float, record: ImpulseRecord, result: OneEvaluation) -> None:
        before = self.confidence
        low = -1.0 if self.spec.kind == "signed" else 0.0
        c = min(1.0, max(low, self.confidence + result.delta))
        if result.dampen:
            c = math.copysign(max(abs(c) - result.dampen, 0.0), c)
        self.confidence = self.bound(c)
        for rule, change in zip(self.compiled.reflexes, result.changes, strict=True):
            if change:
                self.request(rule.reflex.parameter, change, reflex=True)
        self.client.emit("evaluation", impulse=record.index, agent=self.name,
                         fired=[[label, round(a, 6)] for label, a in result.fired()],
                         delta=round(result.delta, 6), dampen=round(result.dampen, 6),
                         before=round(before, 6), after=round(self.confidence, 6))

    def bound(self, confidence: float) -> float:
        return confidence

    def request(self, parameter: str, delta: float, *, reflex: bool) -> None:
        self._seq += 1
        self._changes.append(ParameterChange(self._seq, parameter, delta, reflex))
        del self._changes[:-ChangeRequests.HISTORY]
        self.client.set(keys.request(self.name), ChangeRequests(self.name, tuple(self._changes)))

    def act(self, t: float) -> None:
        """What this kind does after the impulse (if any) was taken in."""

    def applies(self) -> bool:
        """Whether impulses on the current path are this agent's business."""
        return True

    def retire(self) -> None:
        """Withdraw what this agent publishes, so that readers see it disconnected."""
        self.client.clear(keys.confidence(self.name))


class ShapeVoter(AgentShell):
    def reads(self) -> list[str]:
        return [*super().reads(), keys.TOKEN, keys.LEASE, keys.RUNNER_UP]

    def writes(self) -> list[str]:
        return [*super().writes(), keys.TOKEN, keys.LEASE, keys.SHAPE, keys.RUNNER_UP,
                keys.RUNNER_UP_CONFIDENCE]

    @property
    def family(self) -> str:
        return self.spec.votes_for

    def holds_token(self) -> bool:
        return self.client.get(keys.TOKEN) == self.name

    def bound(self, confidence: float) -> float:
        return max(confidence, self.spec.floor) if self.holds_token() else confidence

    def act(self, t: float) -> None:
        runner: RunnerUp | None = self.client.get(keys.RUNNER_UP)
        if self.holds_token():
            self.client.set(keys.LEASE, self.name)
            self.confidence = max(self.confidence, self.spec.floor)
            if runner is None:
                return
            if runner.agent == self.name:
                self._withdraw()
                return
            latest = self.client.entry(keys.IMPULSE)
            if latest is not None and t - latest.t < ARBITRATION_SETTLE:
                return  # the other voters may not have answered this impulse yet
            if runner.confidence > self.confidence:
                self.client.set(keys.TOKEN, runner.agent)
                self.client.set(keys.SHAPE, runner.family)
                self._withdraw()
                self.client.emit("shape", **{"from": self.family, "to": runner.family},
                                 agent=runner.agent, confidence=round(runner.confidence, 6),
                                 holder_confidence=round(self.confidence, 6))
            return
        mine = runner is not None and runner.agent == self.name
        if mine and self.confidence > self.spec.threshold and self._lease_lapsed(t):
            self._take_lapsed_token(t, runner)
            return
        if self.confidence > self.spec.threshold:
            if runner is None or mine or self.confidence > runner.confidence:
                self.client.set(keys.RUNNER_UP, RunnerUp(self.name, self.family,
                                                         self.confidence))
                self.client.set(keys.RUNNER_UP_CONFIDENCE, self.confidence)
        elif mine:
            self._withdraw()

    def _lease_lapsed(self, t: float) -> bool:
        """Whether the token's holder has stopped renewing it: the newer of the token's and
        the lease's write times (a holder just handed the token has not ticked yet) is older
        than the lease."""
        token, lease = self.client.entry(keys.TOKEN), self.client.entry(keys.LEASE)
        if token is None:
            return True
        renewed = token.t
        if lease is not None and lease.value == token.value:
            renewed = max(renewed, lease.t)
        return t - renewed > TOKEN_LEASE

    def _take_lapsed_token(self, t: float, runner: RunnerUp) -> None:
        """The normal rule with a holder that is gone: its confidence counts as nothing, so
        the posted runner-up (this agent) wins, once every voter has answered the impulse."""
        latest = self.client.entry(keys.IMPULSE)
        if latest is not None and t - latest.t < ARBITRATION_SETTLE:
            return
        lapsed = self.client.get(keys.TOKEN)
        shape = self.client.get(keys.SHAPE)
        self.client.set(keys.TOKEN, self.name)
        self.client.set(keys.LEASE, self.name)
        self.client.set(keys.SHAPE, self.family)
        self._withdraw()
        self.client.emit("token", agent=self.name, lapsed=lapsed,
                         reason="the holder's lease lapsed",
                         confidence=round(self.confidence, 6))
        if shape != self.family:
            self.client.emit("shape", **{"from": shape, "to": self.family}, agent=self.name,
                             confidence=round(runner.confidence, 6), holder_confidence=0.0)
        self.confidence = max(self.confidence, self.spec.floor)

    def _withdraw(self) -> None:
        self.client.clear(keys.RUNNER_UP)
        self.client.set(keys.RUNNER_UP_CONFIDENCE, 0.0)

    def retire(self) -> None:
        runner = self.client.get(keys.RUNNER_UP)
        if runner is not None and runner.agent == self.name:
            self._withdraw()
        if self.holds_token():  # the lease ends now, not a lease-time later
            self.client.clear(keys.LEASE)
        super().retire()


class ParameterAgent(AgentShell):
    """Builds confidence that its parameter should move, while the current family uses it:
    the cross's thickness means nothing on a rectangle, so impulses there are not for it."""

    def reads(self) -> list[str]:
        return [*super().reads(), keys.USES]

    def applies(self) -> bool:
        uses = self.client.get(keys.USES)
        return uses is None or self.spec.parameter in uses

    def act(self, t: float) -> None:
        threshold, step = self.spec.threshold, self.spec.step
        if self.confidence >= threshold:
            self.request(self.spec.parameter, step, reflex=False)
            self.confidence = 0.0
        elif self.spec.kind == "signed" and self.confidence <= -threshold:
            self.request(self.spec.parameter, -step, reflex=False)
            self.confidence = 0.0


class SensorAgent(AgentShell):
    """A virtual sensor: it ignores impulses and publishes a level every tick."""

    def writes(self) -> list[str]:
        return [*super().writes(), self.spec.publishes]

    def tick(self, t: float) -> None:
        self._t = t
        values = self._blackboard_values(t)
        level = self.compiled.evaluate_one(values).level
        self.confidence = float(level)
        self.client.set(self.spec.publishes, self.confidence)
        self.client.set(keys.confidence(self.name), self.confidence)

    def retire(self) -> None:
        self.client.clear(self.spec.publishes)
        super().retire()


class _Rate:
    """d(value)/dt, first-order smoothed; None while the source is disconnected."""

    def __init__(self) -> None:
        self.t = None
        self.value = None
        self.rate = 0.0

    def update(self, t: float, value) -> float | None:
        if not isinstance(value, (int, float)):
            self.t = self.value = None
            return None
        if self.t is not None and t > self.t:
            raw = (value - self.value) / (t - self.t)
            alpha = 1.0 - math.exp(-(t - self.t) / RATE_TIME_CONSTANT)
            self.rate += alpha * (raw - self.rate)
        self.t, self.value = t, float(value)
        return self.rate


SHELLS = {"shape": ShapeVoter, "parameter": ParameterAgent, "signed": ParameterAgent,
          "sensor": SensorAgent}


def make_agent(compiled: CompiledAgent, board: Blackboard, features: dict[str, Feature], *,
               period: float, phase: float = 0.0) -> AgentShell:
    return SHELLS[compiled.agent.kind](compiled, board, features, period=period, phase=phase)
