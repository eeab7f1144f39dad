"""Assembling a running network from rule files, and changing it while it runs.

`Network` owns the blackboard and the scheduler, builds one shell per agent of the rule
files, plus carttraj and preprocessing, and gives the start shape's voter the token. It
also contains faults: an agent that raises is recorded as an `agent_fault` event and stops,
and the rest run on. Agents can be added, removed or replaced at run time (the paper's
Onika reconfiguration) by name or from a rule file.
"""

from __future__ import annotations

import functools
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from nudge.dsl import CompiledAgent, Program, compile_program, load_program

from . import keys
from .blackboard import Blackboard
from .carttraj import CartTraj
from .features import GeometricFeatures
from .preprocessing import ForcePreprocessor
from .scheduler import Scheduler, Task
from .shell import AgentShell, make_agent
from .utility_agents import CartTrajAgent, PreprocessingAgent


@dataclass(frozen=True, slots=True)
class Rates:
    """Periods of the agent kinds [s], after the paper's section 5 figures."""

    perception: float = 1 / 30  # shape and parameter agents: tens of Hz
    sensor: float = 1 / 20  # virtual sensors such as confusion
    preprocessing: float = 1 / 500  # a few hundred Hz
    carttraj: float = 1e-2  # the servo extrapolates between writes (runtime/reference.py)


# How a network's tasks are run: "fast" lets the scheduler advance quiet stretches in blocks
# and a plant fuse its own agents into one step, where they can; "reference" runs every
# agent as its own periodic task, tick by tick, as the paper's structure reads. Both give the
# same events (tests/sessions/test_loop_equality.py); the reference is for tests.
LOOPS = ("fast", "reference")


def _phase(name: str, period: float) -> float:
    """A fixed, name-derived phase, so agents are not all due at the same instant."""
    return (zlib.crc32(name.encode()) % 1000) / 1000.0 * period


class Network:
    def __init__(self, program: Program, *, start_shape: str, traj: CartTraj,
                 rates: Rates = Rates(), jitter: float = 0.0, seed: int = 0,
                 on_event: Callable[[str, dict], None] | None = None,
                 preprocessor=None, input_key: str = keys.WRENCH, loop: str = "fast"):
        if loop not in LOOPS:
            raise ValueError(f"loop '{loop}'; valid: {', '.join(LOOPS)}")
        self.loop = loop
        self.program = program
        self.rates = rates
        self.events = on_event
        self.scheduler = Scheduler(jitter=jitter, seed=seed, on_error=self._fault)
        # The scheduler's clock, read on every write: getattr through a partial runs in C,
        # without the Python frame a lambda costs.
        self.board = Blackboard(clock=functools.partial(getattr, self.scheduler, "now"),
                                on_event=self._event)
        self.agents: dict[str, AgentShell] = {}
        compiled = compile_program(program)
        for name in sorted(compiled.agents):
            self.add_agent(compiled.agents[name])
        preprocessor = preprocessor if preprocessor is not None else ForcePreprocessor()
        preprocessor.geometric = GeometricFeatures(program.features, traj.catalog)
        self.carttraj = CartTrajAgent(
            traj, self.board, period=rates.carttraj,
            bounds={name: p.bounds for name, p in program.parameters.items()})
        self.preprocessing = PreprocessingAgent(
            self.board, preprocessor, source_key=input_key, period=rates.preprocessing,
            name="preft" if input_key == keys.WRENCH else "pretb")
        for utility in (self.carttraj, self.preprocessing):
            self.scheduler.add(utility.name, utility.period, utility.tick,
                               phase=_phase(utility.name, utility.period))
        self._hand_token(start_shape)

    def _event(self, kind: str, fields: dict) -> None:
        if self.events is not None:
            fields.pop("source", None)
            self.events(kind, fields)

    def _hand_token(self, shape: str) -> None:
        setup = self.board.client("setup", writes=[keys.TOKEN, keys.LEASE, keys.SHAPE,
                                                   keys.RUNNER_UP_CONFIDENCE])
        self._setup = setup
        setup.set(keys.SHAPE, shape)
        setup.set(keys.RUNNER_UP_CONFIDENCE, 0.0)
        holders = [a for a in self.agents.values()
                   if a.spec.kind == "shape" and a.spec.votes_for == shape]
        if holders:
            setup.set(keys.TOKEN, holders[0].name)
            holders[0].confidence = holders[0].spec.floor

    # ---- reconfiguration ------------------------------------------------------------------
    def add_agent(self, compiled: CompiledAgent) -> AgentShell:
        name = compiled.agent.name
        if name in self.agents:
            raise ValueError(f"an agent named '{name}' is already running; replace it instead")
        period = self.rates.sensor if compiled.agent.kind == "sensor" else self.rates.perception
        shell = make_agent(compiled.prepare(), self.board, self.program.features, period=period,
                           phase=_phase(name, period))
        self.agents[name] = shell
        self.scheduler.add(name, period, shell.tick,
                           phase=max(self.scheduler.now, shell.phase))
        return shell

    def remove_agent(self, name: str) -> None:
        if name not in self.agents:
            raise KeyError(f"no agent named '{name}' is running; running: "
                           f"{', '.join(sorted(self.agents))}")
        self.scheduler.remove(name)
        self.agents.pop(name).retire()

    def replace_agent(self, compiled: CompiledAgent) -> AgentShell:
        """Swap an agent for a new version, keeping its confidence (and so the token)."""
        old = self.agents.get(compiled.agent.name)
        if old is not None:
            self.remove_agent(old.name)
        shell = self.add_agent(compiled)
        if old is not None:
            shell.confidence = old.confidence
            if self.value(keys.TOKEN) == shell.name:  # renewed for it until its first tick
                self._setup.set(keys.LEASE, shell.name)
        return shell

    def load_agents(self, path: str | Path) -> list[AgentShell]:
        """Add or replace every agent of a rule file (it may `use` shared definitions: those
        beside it, in the running rules' folders, or the shipped rules)."""
        from nudge.rules import rules_dir

        roots = {Path(f.path).parent for f in self.program.files} | {rules_dir()}
        program = load_program([path], roots=roots)
        compiled = compile_program(program)
        for name, feature in program.features.items():
            self.program.features.setdefault(name, feature)
        return [self.replace_agent(agent) for agent in compiled.agents.values()]

    # ---- running -------------------------------------------------------------------------------
    def _fault(self, task: Task, t: float, error: BaseException) -> None:
        """Contain a perception agent's failure; anything else (a backend) is fatal."""
        if task.name not in self.agents:
            raise error
        self.scheduler.remove(task.name)
        shell = self.agents.pop(task.name)
        try:
            shell.retire()
        except Exception:  # noqa: BLE001, S110 - a broken agent may fail to retire too
            pass
        self._event("agent_fault", {"t": t, "agent": task.name,
                                    "error": f"{type(error).__name__}: {error}"})

    def add_task(self, name: str, period: float, fn, *, phase: float = 0.0) -> None:
        """A task that is not an agent of the rule files: a backend, a recorder, a script."""
        self.scheduler.add(name, period, fn, phase=phase)

    def run_until(self, t_end: float) -> None:
        self.scheduler.run_until(t_end)

    def value(self, key: str):
        """Read any blackboard value from outside the network (tests, recording)."""
        entry = self.board.store.get(key)
        return None if entry is None else entry.value
