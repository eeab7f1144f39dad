"""Replaying an impulse script: network, backend, operator and recorder on one clock.

`run_script` builds the agent network from the rule files, the chosen backend (the plant the
operator pushes on) and the scripted operator, runs them for the script's duration in
simulated time, and returns the event log and the trace. Nothing here depends on which
shapes or parameters exist: they come from the rule files and the path registry.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from nudge.dsl import load_program
from nudge.dsl.model import Program
from nudge.dsl.suggestions import suggest
from nudge.rules import rules_dir
from nudge.runtime import keys
from nudge.runtime.carttraj import CartTraj
from nudge.runtime.engine import start_network
from nudge.runtime.network import Network
from nudge.runtime.paths import FamilyCatalog, RuleRuntimeError
from nudge.runtime.preprocessing import TrackballPreprocessor
from nudge.runtime.utility_agents import TRACKBALL
from nudge.sim.kinematic import KinematicBackend
from nudge.sim.trackball import GAIN, TrackballDevice

from .operator import ScriptedOperator
from .recorder import (
    EVENTS_SCHEMA,
    TRACE_COLUMNS,
    EventLog,
    TraceRecorder,
    event_line,
    write_run,
)
from .run_output import RunStream
from .script import Script, ScriptError

DEFAULT_BACKEND = "mujoco"
TRACE_PERIOD = 0.01  # [s] 100 Hz
DIRECTIVE_PERIOD = 0.01  # [s] how often due directives are looked for
PROGRESS_STEP = 0.5  # [s] of simulated time between two calls of `run_script`'s `progress`


def _wrist_faults(script: Script) -> tuple:
    """The script's faults lie in the reading preprocessing takes: the wrist sensor's,
    unless the operator's hand is on the trackball."""
    return script.faults if script.input == "force" else ()


def _kinematic(network: Network, operator: ScriptedOperator, script: Script, seed: int):
    return KinematicBackend(network.board, operator, seed=seed, noise=script.noise,
                            faults=_wrist_faults(script))


def _mujoco(network: Network, operator: ScriptedOperator, script: Script, seed: int):
    from nudge.sim.mujoco_backend import MujocoBackend  # heavy: imported only when asked for

    return MujocoBackend(network, operator, seed=seed, noise=script.noise,
                         faults=_wrist_faults(script))


BACKENDS: dict[str, Callable] = {"kinematic": _kinematic, "mujoco": _mujoco}


@dataclass
class RunResult:
    script: Script
    events: EventLog
    trace: TraceRecorder
    network: Network
    backend: object
    error: RuleRuntimeError | None = None  # set when a rule file stopped the run early
    interrupted: bool = False  # Ctrl+C (or SIGTERM, as the CLI maps it) stopped it early
    fault: Exception | None = None  # set when the plant or the machinery failed mid-run
    stream: RunStream | None = None  # where the run was streamed, if it was

    def write(self, out_dir: Path) -> None:
        """The run folder: the streamed files moved into place, or written now."""
        if self.stream is not None and self.stream.out == out_dir:
            self.stream.commit()
        else:
            write_run(out_dir, self.events, self.trace)


@dataclass
class Session:
    """A network, its plant, operator and recorder, wired and ready to run (or run live)."""

    script: Script
    events: EventLog
    network: Network
    backend: object
    operator: ScriptedOperator
    recorder: TraceRecorder
    traj: CartTraj
    stream: RunStream | None = None

    def finish(self, t: float, reason: str = "duration") -> RunResult:
        """Log what never happened and how it ended; the run stops at `t` for `reason`
        (`duration`, `interrupted`, `rule error`, `fault`). A streamed run's files are
        complete once this returns; `RunResult.write` moves them into place."""
        self.network.preprocessing.finish(t)  # a sensor fault still under way ends here
        if reason == "duration":
            for number in self.operator.unfired():
                self.events("impulse_not_fired", {"t": t, "number": number})
        final = {k: round(v, 6) for k, v in self.traj.params.items()}
        self.events("end", {"t": t, "shape": self.traj.family, "params": final,
                            "reason": reason})
        if self.stream is not None:
            self.stream.close()
        return RunResult(self.script, self.events, self.recorder, self.network, self.backend,
                         interrupted=reason == "interrupted", stream=self.stream)


def assemble(script: Script, *, base: Path = Path("."), backend: str | None = None,
             seed: int | None = None, rules: Path | None = None,
             observe: Callable[[str, dict], None] | None = None, operator=None,
             record: bool = True, program: Program | None = None, out: Path | None = None,
             plant: Callable | None = None, loop: str = "fast", **start_fields) -> Session:
    """Build everything a run needs. `observe` sees every event after it is logged (the live
    viewer prints some); `operator` replaces the script's impulses (the benchmark's
    performers, which watch the run: they are given the session's `traj` to look at);
    `record=False` keeps no trace; `program` is an already loaded rule program (then
    `rules` only names where it came from); `out` streams the run's files as it goes (see
    `RunStream`; nothing is made there until the run is built); `plant(network, operator,
    script, seed)` builds a plant of the caller's (`backend` then only names it: the log of
    `nudge replay`); `loop` is "fast" or, for tests, "reference" (`runtime.network.LOOPS`);
    `start_fields` are added to the `start` event."""
    seed = script.seed if seed is None else seed
    backend_name = backend or script.backend or DEFAULT_BACKEND
    if program is None:
        program = load_program([rules or script.resolve(base) or rules_dir()], roots=[rules_dir()])
    if not program.agents:
        raise ScriptError(f"{rules or script.resolve(base)}: the rule files declare no agents, "
                          "so nothing would read the impulses; a rules folder needs at least "
                          "one agent (see docs/language.md)")
    start = script.start
    catalog = FamilyCatalog(program)
    _check_start(script, catalog)
    events = EventLog()

    def on_event(kind: str, fields: dict) -> None:
        if kind == "impulse":  # which of the script's impulses the detected one is
            fields.update(script_impulse(operator, fields["t_start"], fields["t"]))
        events(kind, fields)
        if observe is not None:
            observe(kind, events.events[-1])

    operator = ScriptedOperator(script.impulses) if operator is None else operator
    trackball = script.input == "trackball"
    network, traj = start_network(
        program, start=start.shape, period=script.period, params=start.params, seed=seed,
        jitter=script.jitter, on_event=on_event,
        preprocessor=TrackballPreprocessor(gain=GAIN) if trackball else None,
        input_key=TRACKBALL if trackball else keys.WRENCH, loop=loop)
    # With a trackball the hand is on the device, not on the tool: the plant feels nothing.
    plant = (plant or BACKENDS[backend_name])(
        network, ScriptedOperator(()) if trackball else operator, script, seed)
    for task in getattr(plant, "tasks", lambda: [plant])():
        network.add_task(task.name, task.period, task.tick)
    if _wrist_faults(script) and getattr(plant, "faults", None) is None:
        raise ScriptError(f"faults: the {backend_name} backend injects no sensor faults")
    sensor = getattr(plant, "sensor_spec", None)  # what the plant declares of its sensor
    if trackball:
        device = TrackballDevice(network.board, operator, noise=script.noise / GAIN,
                                 seed=seed, faults=script.faults)
        network.add_task(device.name, device.period, device.tick)
        sensor = device.sensor_spec
    if sensor is not None:
        network.preprocessing.sensor = sensor
    _schedule_directives(network, script, base)
    agents = sorted(network.agents)
    parameters = tuple(traj.params)
    stream = RunStream(out) if out is not None else None
    if stream is not None:
        for event in events.events:  # whatever was logged while the network was built
            stream.event(event_line(event))
        events.sink = stream.event
    recorder = TraceRecorder(
        TRACE_COLUMNS + parameters + tuple(keys.confidence(a) for a in agents)
        + (keys.RUNNER_UP_CONFIDENCE,),
        _sampler(network, plant, agents, parameters), period=TRACE_PERIOD,
        sink=stream.trace if stream is not None and record else None)
    if record:
        network.add_task(recorder.name, recorder.period, recorder.tick)
    params = {k: round(v, 6) for k, v in traj.params.items()}
    on_event("start", {
        "t": 0.0, "schema": EVENTS_SCHEMA, "script": script.source, "shape": start.shape,
        "params": params,
        "period": round(traj.period, 6),  # the lap time used (see `adjusted` below)
        "seed": seed, "backend": backend_name, "input": script.input, "agents": agents,
        # where the rules came from, absolute, so that `nudge explain` finds them anywhere
        "rules": str(Path(rules or script.resolve(base)).resolve())
        if (rules or script.rules) else "shipped",
        # what a reader of the log (the figure, say) needs, so that it knows no names itself
        "families": list(catalog.names()),
        "family_colors": {name: catalog.color(name) for name in catalog.names()
                          if catalog.color(name)},
        "agent_families": {a: network.agents[a].spec.votes_for for a in agents
                           if network.agents[a].spec.kind == "shape"},
        "agent_kinds": {a: network.agents[a].spec.kind for a in agents},
        "parameter_units": {p: program.parameters[p].unit for p in parameters
                            if p in program.parameters},
        **({"faults": [f.model_dump(exclude_none=True) for f in script.faults]}
           if script.faults else {}),
        **start_fields})
    if traj.lap.slowed:  # a lap too fast for the speed limit: slowed, and said so
        on_event("adjusted", {
            "t": 0.0, "field": "period", "asked": script.period, "used": round(traj.period, 6),
            "reason": f"a {script.period:g} s lap of this path would pass the "
                      f"{traj.limits.speed:g} m/s lap speed limit"})
    return Session(script, events, network, plant, operator, recorder, traj, stream)


def script_impulse(operator, t_start: float, t_end: float) -> dict:
    """`label` and `script_impulse` (1-based) of the script impulse a detected one overlaps
    most in time, from what the scripted operator applied when; both None when none does
    (a bump, or an operator that is not a script's)."""
    best, overlap = None, 0.0
    for number, start in getattr(operator, "fired", ()):
        spec = operator.pending[number - 1].spec
        shared = min(t_end, start + spec.duration) - max(t_start, start)
        if shared > overlap:
            best, overlap = (number, spec), shared
    if best is None:
        return {"label": None, "script_impulse": None}
    return {"label": best[1].label, "script_impulse": best[0]}


def _check_start(script: Script, catalog: FamilyCatalog) -> None:
    """The script's start against what the rule files declare, naming the field."""
    start = script.start
    problems = []
    if not catalog.names():
        raise ScriptError("the rules declare no family: is the rules folder the right one, "
                          "and does it hold the *.nudge files (families.nudge among them)?")
    if start.shape not in catalog.names():
        problems.append(f"start.shape: unknown family '{start.shape}'"
                        f"{suggest(start.shape, catalog.names())}; the rules declare: "
                        f"{', '.join(sorted(catalog.names()))}")
    for name, value in start.params.items():
        if name not in catalog.parameters:
            problems.append(f"start.{name}: no such parameter"
                            f"{suggest(name, catalog.parameters)}; the rules declare: "
                            f"{', '.join(sorted(catalog.parameters))}")
            continue
        low, high = catalog.parameters[name].bounds
        if not low <= value <= high:
            problems.append(f"start.{name}: {value:g} is outside the range the rules declare, "
                            f"[{low:g}, {high:g}] (values are in metres)")
    if problems:
        raise ScriptError("invalid script\n" + "\n".join(problems))


def run_script(script: Script, *, base: Path = Path("."), backend: str | None = None,
               seed: int | None = None, rules: Path | None = None,
               out: Path | None = None, plant: Callable | None = None,
               progress: Callable[[float], None] | None = None, loop: str = "fast"
               ) -> RunResult:
    """Run the script for its duration. With `out`, the run streams to disk as it goes and
    `RunResult.write(out)` puts it in place. A run cut short (a rule error, Ctrl+C, a fault
    of the plant) still ends with an `end` event saying why, and keeps what it recorded.
    `plant` is a plant of the caller's (see `assemble`); `progress` is called with the
    simulated time every PROGRESS_STEP seconds of it (the run goes in steps then, which
    changes nothing it does); `loop` as for `assemble`."""
    session = assemble(script, base=base, backend=backend, seed=seed, rules=rules, out=out,
                       plant=plant, loop=loop)
    try:
        _run_until(session.network, script.duration, progress)
    except RuleRuntimeError as error:
        t = session.network.scheduler.now
        session.events("run_stopped", {"t": t, "error": error.render()})
        result = session.finish(t, reason="rule error")
        result.error = error
        return result
    except KeyboardInterrupt:  # what was simulated so far is kept, and says why it ends
        return session.finish(session.network.scheduler.now, reason="interrupted")
    except Exception as error:  # noqa: BLE001 - a plant fault ends the run, not the record
        t = session.network.scheduler.now
        session.events("run_stopped", {"t": t, "error": f"{type(error).__name__}: {error}"})
        result = session.finish(t, reason="fault")
        result.fault = error
        return result
    return session.finish(script.duration)


def _run_until(network: Network, end: float, progress: Callable[[float], None] | None) -> None:
    if progress is None:
        network.run_until(end)
        return
    steps = math.ceil(end / PROGRESS_STEP - 1e-9)
    for k in range(1, steps + 1):
        t = min(k * PROGRESS_STEP, end)
        network.run_until(t)
        progress(t)


def _sampler(network: Network, plant, agents: list[str], parameters: tuple[str, ...]):
    # The blackboard columns after the fixed ones, read straight from the store (what
    # `network.value` does, without its call per cell: this runs at 100 Hz, 20-odd cells).
    board_keys = (keys.SHAPE, *(keys.param(name) for name in parameters),
                  *(keys.confidence(a) for a in agents), keys.RUNNER_UP_CONFIDENCE)
    entry_of = network.board.store.get

    def sample(t: float) -> list | None:
        if entry_of(keys.REFERENCE) is None:
            return None  # nothing has moved yet
        wrench = network.value(keys.WRENCH)
        fx, fz = (float(wrench[0]), float(wrench[1])) if wrench is not None else (None, None)
        row = [round(t, 6), float(plant.position[0]), float(plant.position[1]),
               float(plant.reference[0]), float(plant.reference[1]), fx, fz]
        row += [None if (entry := entry_of(k)) is None else entry.value for k in board_keys]
        return row

    return sample


def _schedule_directives(network: Network, script: Script, base: Path) -> None:
    pending = sorted(script.directives, key=lambda d: d.at)
    if not pending:
        return

    def apply_due(t: float) -> None:
        while pending and pending[0].at <= t + 1e-9:
            directive = pending.pop(0)
            try:
                if directive.remove is not None:
                    network.remove_agent(directive.remove)
                    detail = {"remove": directive.remove}
                else:
                    added = network.load_agents(base / directive.add)
                    detail = {"add": directive.add, "agents": sorted(a.name for a in added)}
                network.board.emit("reconfigure", **detail)
            except Exception as error:  # noqa: BLE001 - a bad directive is logged, not fatal
                network.board.emit("reconfigure_failed", directive=directive.model_dump(
                    exclude_none=True), error=f"{type(error).__name__}: {error}")

    network.add_task("directives", DIRECTIVE_PERIOD, apply_due)
