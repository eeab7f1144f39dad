"""The perception benchmark: a population of operators performing every gesture, and the
operator who wants nothing, against a folder of rule files.

Each trial draws its own operator from its seed: a path size across the parameters'
declared ranges, a period of 4 to 12 s, a style (force, duration, profile, aim, direction
error, one impulse per pass or several) and sensor noise. The seeds are split: `train` and
`test` draw from disjoint seed streams, so that rules tuned on one are judged on the other.

A gesture trial runs until the operator sees what it wanted (then one more lap, to see that
it holds) or gives up after `MAX_IMPULSES`. A disturbance trial runs `PROTOCOL_LAPS` laps
of sensor noise alone, of accidental bumps, or of a hand resting on the tool, and counts
every change of shape or parameter: none was asked for.
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Callable, Iterable, Sequence
from dataclasses import asdict, dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np
import yaml

from nudge.dsl import load_program
from nudge.dsl.model import Program
from nudge.rules import rules_dir
from nudge.runtime.paths import FamilyCatalog, PathParams
from nudge.sessions.recorder import write_run
from nudge.sessions.script import Script, Start
from nudge.sessions.session import Session, assemble

from .ablation import ablate
from .gestures import Gesture, gesture_files, load_gestures
from .performer import Disturbances, Performer, Style
from .pools import make_pool

SPLITS = {"train": 0, "test": 1}
PERIOD_RANGE = (4.0, 12.0)  # [s]
NOISE_RANGE = (0.1, 0.5)  # [N] sensor noise in gesture trials
PROTOCOLS = ("noise", "bumps", "lean")
PROTOCOL_NOISE = (0.2, 1.0)  # [N] the noise protocol's sensor noise
PROTOCOL_LAPS = 25
MAX_IMPULSES = 8
SUCCESS_WITHIN = 5
ROOM = 0.02  # [m] a parameter asked to move starts at least this far from its bound


@dataclass(frozen=True)
class Trial:
    kind: str  # "gesture" or a protocol
    name: str
    split: str
    index: int

    def rng(self, seed: int) -> np.random.Generator:
        words = [seed, SPLITS[self.split], zlib.crc32(f"{self.kind}:{self.name}".encode()),
                 self.index]
        return np.random.default_rng(np.random.SeedSequence(words))


@dataclass
class Outcome:
    trial: Trial
    family: str
    params: dict[str, float]
    period: float
    laps: float
    success: bool = False
    impulses: int | None = None  # to intent, when reached
    fired: int = 0
    wrong_shape: int = 0  # switches to a family that was not wanted
    unasked: int = 0  # parameter moves not asked for (another parameter, or the wrong way)
    flip_flops: int = 0  # changes that undo an earlier change of the same trial
    changes: int = 0  # every shape or parameter change
    style: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Setup:
    """What every trial of a benchmark run shares: where the rules and gestures are, the
    backend, the operators' seed, and any ablation."""

    rules: str
    gestures: str
    backend: str = "kinematic"
    seed: int = 0
    mechanisms: tuple[str, ...] = ()  # see `nudge.lab.ablation`
    without: tuple[str, ...] = ()  # agents left out


@lru_cache(maxsize=8)  # a tuning study loads a new rule set every trial
def _world(setup: Setup) -> tuple[Program, FamilyCatalog, tuple[Gesture, ...]]:
    program = load_program([Path(setup.rules)], roots=[rules_dir()])
    program = ablate(program, mechanisms=setup.mechanisms, without=setup.without)
    catalog = FamilyCatalog(program)
    return program, catalog, tuple(load_gestures(Path(setup.gestures), catalog))


def gesture_folder(rules: Path | None) -> Path:
    """The rules folder if it holds gesture files, else the shipped gestures."""
    if rules is not None and gesture_files(Path(rules)):
        return Path(rules)
    return rules_dir()


def make_setup(rules: Path | None = None, *, backend: str = "kinematic", seed: int = 0,
               mechanisms: Iterable[str] = (), without: Iterable[str] = ()) -> Setup:
    folder = Path(rules or rules_dir()).resolve()
    return Setup(str(folder), str(gesture_folder(folder).resolve()), backend, seed,
                 tuple(mechanisms), tuple(without))


def gestures_of(setup: Setup) -> tuple[Gesture, ...]:
    return _world(setup)[2]


def program_of(setup: Setup) -> Program:
    """The checked rule program the setup's runs use (with its ablation, if any)."""
    return _world(setup)[0]


def sample_params(catalog: FamilyCatalog, family: str, moves: dict[str, int],
                  rng: np.random.Generator, *, target: str | None = None) -> PathParams:
    """Parameter values across the declared ranges, with room for the asked moves, that
    both the start family and the `target` family take as they are (a family's limits,
    such as the cross's arms at most half the box, hold for both)."""
    for _ in range(50):
        asked = {}
        for name, param in catalog.parameters.items():
            low, high = param.bounds
            if moves.get(name) == 1:
                high -= ROOM
            elif moves.get(name) == -1:
                low += ROOM
            asked[name] = float(rng.uniform(low, high))
        if target is not None and target != family:
            asked = dict(catalog.clamp(target, asked)[0])
        used, moved = catalog.clamp(family, asked)
        room = all(moves.get(n, 0) == 0 or n not in moved for n in asked)
        # a family's limit (the cross's arms at most half the box) must leave room too
        if room and all(_has_room(catalog, family, used, n, d) for n, d in moves.items()):
            return used
    raise ValueError(f"no parameter values of '{family}' leave room for {moves}")


def _has_room(catalog: FamilyCatalog, family: str, params: PathParams, name: str,
              direction: int) -> bool:
    moved = params.replace(**{name: params[name] + direction * ROOM})
    used, _ = catalog.clamp(family, moved)
    return abs(used[name] - params[name]) >= ROOM - 1e-9


def run_trial(trial: Trial, setup: Setup, *, keep: Path | None = None) -> Outcome:
    """One trial; with `keep`, its run folder (events.jsonl, trace.csv) is written there, for
    `nudge explain` and `nudge plot`."""
    program, catalog, gestures = _world(setup)
    rng = trial.rng(setup.seed)
    period = float(rng.uniform(*PERIOD_RANGE))
    sessions: list[Session] = []

    def start(script: Script, operator) -> Session:
        sessions.append(assemble(script, backend=setup.backend, rules=Path(setup.rules),
                                 program=program, operator=operator, record=keep is not None,
                                 trial=trial_name(trial)))
        return sessions[-1]

    if trial.kind == "gesture":
        gesture = next(g for g in gestures if g.name == trial.name)
        outcome = _gesture_trial(trial, gesture, catalog, rng, period, start)
    else:
        outcome = _protocol_trial(trial, catalog, rng, period, start)
    if keep is not None:
        session = sessions[0]
        session.events("end", {"t": session.network.scheduler.now,
                               "shape": session.traj.family,
                               "params": {k: round(v, 6) for k, v in session.traj.params.items()}})
        write_run(keep, session.events, session.recorder)
        script = replay_script(trial, session, setup)
        if script is not None:
            (keep / "script.yaml").write_text(script, encoding="utf-8")
    return outcome


def replay_script(trial: Trial, session: Session, setup: Setup) -> str | None:
    """The trial as an impulse script for `nudge sim`: the same start, seed, noise, rules and
    backend, and each push the operator gave at the time it gave it, so that the replay is
    the same run. None for a resting hand, whose slow lean no script profile describes. An
    ablation is not something a script can say: the description says it was one."""
    operator = session.operator
    if isinstance(operator, Performer):
        pushes = operator.performance.pushes
        what = f"the perception benchmark's '{trial.name}', {trial.split} trial {trial.index}"
    elif trial.kind == "lean":
        return None
    else:
        pushes = [(e.t, e.force, e.duration, e.profile) for e in operator.events]
        what = f"the perception benchmark's {trial.kind} protocol, {trial.split} run {trial.index}"
    script = session.script
    if setup.mechanisms or setup.without:
        what += (f" (run with {', '.join(setup.mechanisms + setup.without)} taken out: "
                 "nudge sim replays it with every agent and rule)")
    data = {
        "description": what,
        "start": {"shape": script.start.shape,
                  **{k: round(v, 6) for k, v in script.start.params.items()}},
        "period": round(script.period, 6),
        "duration": round(session.network.scheduler.now, 3),
        "seed": script.seed, "noise": round(script.noise, 6), "backend": setup.backend,
        "impulses": [{"label": f"f{k}", "at": round(t, 6),
                      "force": [round(float(f[0]), 4), round(float(f[1]), 4)],
                      "duration": round(d, 6), "profile": profile}
                     for k, (t, f, d, profile) in enumerate(pushes, start=1)],
    }
    if Path(setup.rules).resolve() != rules_dir().resolve():
        data["rules"] = setup.rules  # absolute: the script may be replayed from anywhere
    return yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=100)


def trial_name(trial: Trial) -> str:
    """A name for a trial's run folder: `rectangle-to-cross.test.3`."""
    slug = "".join(c if c.isalnum() else "-" for c in trial.name.replace("->", "to"))
    slug = "-".join(part for part in slug.split("-") if part)
    return f"{slug}.{trial.split}.{trial.index}"


def _script(family: str, params: PathParams, period: float, noise: float,
            rng: np.random.Generator) -> Script:
    return Script(start=Start(shape=family, **dict(params)), period=period, duration=3600.0,
                  seed=int(rng.integers(1 << 30)), noise=noise)


def _gesture_trial(trial: Trial, gesture: Gesture, catalog: FamilyCatalog,
                   rng: np.random.Generator, period: float, start: Callable) -> Outcome:
    params = sample_params(catalog, gesture.start, gesture.moves, rng,
                           target=gesture.target_shape)
    script = _script(gesture.start, params, period, float(rng.uniform(*NOISE_RANGE)), rng)
    style = Style.sample(rng, period)
    view: dict = {}
    performer = Performer(gesture, style, catalog,
                          lambda: (view["traj"].family, view["traj"].params),
                          rng=rng, begin=float(rng.uniform(0.5, 1.0)) * period, period=period,
                          max_impulses=MAX_IMPULSES)
    session = start(script, performer)
    view["traj"] = session.traj
    t, cap = 0.0, period * (3 + 2 * MAX_IMPULSES)
    done_at = None
    while t < cap:
        t += 0.5
        session.network.run_until(t)
        if performer.done and done_at is None:
            done_at = t
        if done_at is not None and t >= done_at + period + 1.0:
            break
    perf = performer.performance
    events = session.events.events
    shapes = [e for e in events if e["kind"] == "shape"]
    moves = [e for e in events if e["kind"] == "param"]
    outcome = Outcome(trial, gesture.start, dict(params), period, t / period,
                      fired=len(perf.fired), style=asdict(style),
                      changes=len(shapes) + len(moves))
    outcome.wrong_shape = sum(e["to"] != gesture.target_shape for e in shapes)
    outcome.unasked = sum(_unasked(e, gesture.moves) for e in moves)
    outcome.flip_flops = _flip_flops(shapes, moves)
    if perf.reached is not None:
        after = [e for e in shapes + moves if e["t"] > perf.reached + 1e-9]
        outcome.success = not after
        outcome.impulses = perf.impulses_to_intent
    return outcome


def went_right(outcome: Outcome) -> bool:
    """A gesture that reached its intent cleanly, or a protocol run with no change."""
    if outcome.trial.kind == "gesture":
        return outcome.success and not (outcome.wrong_shape or outcome.unasked
                                         or outcome.flip_flops)
    return outcome.changes == 0


def _unasked(event: dict, moves: dict[str, int]) -> bool:
    delta = event["to"] - event["from"]
    return event["name"] not in moves or delta * moves[event["name"]] <= 0


def _flip_flops(shapes: list[dict], moves: list[dict]) -> int:
    """Changes that go back: a shape left for one that was held before, a parameter moved
    against its own previous move."""
    count, seen = 0, set()
    for e in shapes:
        seen.add(e["from"])
        count += e["to"] in seen
    last: dict[str, float] = {}
    for e in moves:
        delta = e["to"] - e["from"]
        if e["name"] in last and last[e["name"]] * delta < 0:
            count += 1
        last[e["name"]] = delta
    return count


def _protocol_trial(trial: Trial, catalog: FamilyCatalog, rng: np.random.Generator,
                    period: float, start: Callable) -> Outcome:
    families = catalog.names()
    family = families[int(rng.integers(len(families)))]
    params = sample_params(catalog, family, {}, rng)
    duration = PROTOCOL_LAPS * period
    if trial.kind == "noise":
        noise, operator = float(rng.uniform(*PROTOCOL_NOISE)), Disturbances([])
    else:
        noise = float(rng.uniform(*NOISE_RANGE))
        make = Disturbances.bumps if trial.kind == "bumps" else Disturbances.leans
        operator = make(rng, duration=duration, period=period)
    script = _script(family, params, period, noise, rng)
    session = start(script, operator)
    session.network.run_until(duration)
    events = session.events.events
    changes = [e for e in events if e["kind"] in ("shape", "param")]
    return Outcome(trial, family, dict(params), period, PROTOCOL_LAPS, changes=len(changes),
                   fired=len(operator.events),
                   flip_flops=_flip_flops([e for e in changes if e["kind"] == "shape"],
                                          [e for e in changes if e["kind"] == "param"]))


def trials_for(gestures: Iterable[Gesture], splits: Sequence[str], n: int,
               protocol_runs: int) -> list[Trial]:
    out = []
    for split in splits:
        for gesture in gestures:
            out += [Trial("gesture", gesture.name, split, i) for i in range(n)]
        for protocol in PROTOCOLS:
            out += [Trial(protocol, protocol, split, i) for i in range(protocol_runs)]
    return out


def run_trials(trials: Sequence[Trial], setup: Setup, *, workers: int = 1,
               progress: Callable[[int, int], None] | None = None) -> list[Outcome]:
    """Every trial's outcome, in the order given, whatever the number of workers: each
    trial draws everything from its own seed."""
    pool = make_pool(workers)
    try:
        return pool.map(run_trial, [(trial, setup) for trial in trials], progress)
    finally:
        pool.close()


@dataclass
class Row:
    name: str
    kind: str
    trials: int
    success: float | None = None  # share of trials that reached the intent, and held
    within5: float | None = None
    impulses: float | None = None  # mean impulses to intent, over the successes
    wrong_shape: float | None = None  # share of trials with a switch to a wrong shape
    unasked: float | None = None  # share of trials with a parameter move not asked for
    flip_flops: int = 0
    laps: float = 0.0
    per_100_laps: float | None = None  # protocols: unintended changes per 100 laps


def summarise(outcomes: Sequence[Outcome], gestures: Sequence[Gesture]) -> list[Row]:
    rows = []
    by_name: dict[tuple[str, str], list[Outcome]] = {}
    for o in outcomes:
        by_name.setdefault((o.trial.kind, o.trial.name), []).append(o)
    kinds = {g.name: ("stress" if g.spec.stress else g.kind) for g in gestures}
    for g in gestures:
        group = by_name.get(("gesture", g.name))
        if group:
            rows.append(_gesture_row(g.name, kinds[g.name], group))
    for kind in ("shape", "parameter", "stress"):
        group = [o for o in outcomes if o.trial.kind == "gesture"
                 and kinds.get(o.trial.name) == kind]
        if group:
            rows.append(_gesture_row(f"all {kind} gestures", "overall", group))
    for protocol in PROTOCOLS:
        group = by_name.get((protocol, protocol))
        if group:
            laps = sum(o.laps for o in group)
            changes = sum(o.changes for o in group)
            rows.append(Row(protocol, "protocol", len(group), laps=laps,
                            flip_flops=sum(o.flip_flops for o in group),
                            per_100_laps=100.0 * changes / laps))
    return rows


def _gesture_row(name: str, kind: str, group: Sequence[Outcome]) -> Row:
    n = len(group)
    wins = [o for o in group if o.success]
    return Row(name, kind, n, success=len(wins) / n,
               within5=sum(o.impulses <= SUCCESS_WITHIN for o in wins) / n,
               impulses=float(np.mean([o.impulses for o in wins])) if wins else None,
               wrong_shape=sum(o.wrong_shape > 0 for o in group) / n,
               unasked=sum(o.unasked > 0 for o in group) / n,
               flip_flops=sum(o.flip_flops for o in group),
               laps=sum(o.laps for o in group))


def render_table(rows: Sequence[Row], *, title: str) -> str:
    def pct(v: float | None) -> str:
        return "-" if v is None else f"{100 * v:.1f} %"

    lines = [title, "",
             f"{'gesture or protocol':<34} {'n':>4} {'success':>8} {'<=5':>8} {'impulses':>8} "
             f"{'wrong':>7} {'unasked':>7} {'flips':>5} {'per 100 laps':>12}"]
    for r in rows:
        if r.kind == "protocol":
            lines.append(f"{r.name + ' (' + format(r.laps, '.0f') + ' laps)':<34} "
                         f"{r.trials:>4} {'':>8} {'':>8} {'':>8} {'':>7} {'':>7} "
                         f"{r.flip_flops:>5} {r.per_100_laps:>12.2f}")
            continue
        if r.kind == "overall" and not lines[-1].startswith("-"):
            lines.append("-" * 100)
        imp = "-" if r.impulses is None else f"{r.impulses:.2f}"
        lines.append(f"{r.name:<34} {r.trials:>4} {pct(r.success):>8} {pct(r.within5):>8} "
                     f"{imp:>8} {pct(r.wrong_shape):>7} {pct(r.unasked):>7} "
                     f"{r.flip_flops:>5} {'':>12}")
    return "\n".join(lines)


def rows_json(rows: Sequence[Row]) -> list[dict]:
    return [{k: (round(v, 6) if isinstance(v, float) and math.isfinite(v) else v)
             for k, v in asdict(r).items()} for r in rows]




def outcome_json(outcome: Outcome) -> dict:
    """One trial's outcome as plain JSON values (floats rounded, so files diff well)."""
    data = asdict(outcome)

    def tidy(value):
        if isinstance(value, float):
            return round(value, 6)
        if isinstance(value, dict):
            return {k: tidy(v) for k, v in value.items()}
        if isinstance(value, (list, tuple)):
            return [tidy(v) for v in value]
        return value

    return tidy(data)
