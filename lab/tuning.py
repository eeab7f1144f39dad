"""Tuning a rule set's marked numbers against the perception benchmark's train split.

A study is an Optuna multi-objective search over the numbers the rule files mark
`tune [low, high]`. Each trial writes the candidate rule set, replays the same train-split
operators on it (every gesture `per_gesture` times, and `laps` laps of each disturbance
protocol) and scores four things to minimise: the share of gestures that failed, the
impulses a success took, the share that went wrong on the way (a wrong shape, a parameter
moved that was not asked for, a change undone), and unintended changes per 100 laps of the
disturbance protocols. The first trial is the rule set as written.

Determinism: the sampler for the n-th completed trial is seeded from the study's seed and n,
and every run is seeded by its trial, so a study is the same on any pool and after a resume.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import tempfile
import warnings
from collections import OrderedDict
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import optuna
from optuna.distributions import FloatDistribution
from optuna.storages import JournalStorage
from optuna.storages.journal import JournalFileBackend
from optuna.trial import FrozenTrial, TrialState

from nudge.dsl import tunables as tn
from nudge.dsl.model import Program

from . import perception
from .gestures import gesture_files
from .pools import Pool, Shared

OBJECTIVES = ("failures", "impulses", "wrong", "unintended")
UNITS = {"failures": "%", "impulses": "impulses", "wrong": "%", "unintended": "per 100 laps"}
# How the chosen point weighs the objectives: one impulse more on average costs as much as
# 10 points of failures, one unintended change per 100 laps as much as 5.
DEFAULT_WEIGHTS = {"failures": 1.0, "impulses": 10.0, "wrong": 1.0, "unintended": 5.0}
STUDY_FILE = "study.journal"
STUDY_NAME = "nudge-tune"


class TuneError(Exception):
    """A study that cannot start or go on as asked; the message says why."""


@dataclass(frozen=True)
class Plan:
    """What a study measures each candidate on; fixed for the study's life."""

    backend: str = "kinematic"
    seed: int = 0
    per_gesture: int = 3  # performances of each gesture per trial, from the train split
    laps: int = 100  # laps of each disturbance protocol per trial
    weights: Mapping[str, float] = field(default_factory=lambda: dict(DEFAULT_WEIGHTS))
    focus: tuple[str, ...] = ()  # gestures (substrings of names) performed more often
    per_focus: int = 12  # performances of each focused gesture per trial

    def key(self) -> dict:
        """What must match for a study on disk to be resumed with this plan."""
        key = {"backend": self.backend, "seed": self.seed, "per_gesture": self.per_gesture,
               "laps": self.laps}
        if self.focus:
            key.update(focus=list(self.focus), per_focus=self.per_focus)
        return key

    def focused(self, gesture: str) -> bool:
        return any(word in gesture for word in self.focus)

    def performances(self, gesture: str) -> int:
        return max(self.per_focus, self.per_gesture) if self.focused(gesture) \
            else self.per_gesture


# ---- a candidate rule set, as text that any worker (on any machine) can load ----------------


class Candidate(Shared):
    """A rule set as the text of its files (rule files and gesture files), so that a worker
    on another machine needs no shared folder. `digest` names it."""

    def __init__(self, files: Mapping[str, str]) -> None:
        self.files = dict(sorted(files.items()))
        blob = "\0".join(f"{k}\0{v}" for k, v in self.files.items())
        self.digest = hashlib.sha256(blob.encode()).hexdigest()[:16]

    @classmethod
    def from_folder(cls, rules: Path, program: Program,
                    values: Mapping[str, float]) -> Candidate:
        rules = Path(rules).resolve()
        texts = dict(_folder_texts(str(rules)))
        for path, text in tn.rewrite(program, values).items():
            texts[str(Path(path).resolve().relative_to(rules))] = text
        return cls(texts)


@lru_cache(maxsize=4)
def _folder_texts(rules: str) -> tuple[tuple[str, str], ...]:
    """A folder's rule files and the gesture files it is measured with, read once per study
    (every trial rewrites only the tuned numbers of these)."""
    folder = Path(rules)
    texts = {str(p.relative_to(folder)): p.read_text(encoding="utf-8")
             for p in sorted(folder.rglob("*.nudge"))}
    for path in gesture_files(perception.gesture_folder(folder)):
        texts.setdefault(path.name, path.read_text(encoding="utf-8"))
    return tuple(texts.items())


_MATERIALISED: OrderedDict[str, perception.Setup] = OrderedDict()
_KEEP = 2  # candidates a worker keeps loaded (a study measures one at a time)


def _setup(candidate: Candidate, backend: str, seed: int) -> perception.Setup:
    """The candidate loaded in this worker: written to a private folder, loaded, and the
    folder removed again (the loaded program is all a run needs)."""
    key = f"{candidate.digest}:{backend}:{seed}"
    setup = _MATERIALISED.get(key)
    if setup is not None:
        _MATERIALISED.move_to_end(key)
        return setup
    folder = Path(tempfile.mkdtemp(prefix=f"nudge-tune-{candidate.digest}-"))
    try:
        for name, text in candidate.files.items():
            (folder / name).parent.mkdir(parents=True, exist_ok=True)
            (folder / name).write_text(text, encoding="utf-8")
        setup = perception.make_setup(folder, backend=backend, seed=seed)
        perception.gestures_of(setup)  # loads the rules and gestures while the folder exists
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    _MATERIALISED[key] = setup
    while len(_MATERIALISED) > _KEEP:
        _MATERIALISED.popitem(last=False)
    return setup


def evaluate(trial: perception.Trial, candidate: Candidate, backend: str,
             seed: int) -> perception.Outcome:
    """One benchmark run of one candidate: the task every pool runs."""
    return perception.run_trial(trial, _setup(candidate, backend, seed))


# ---- scores ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Score:
    failures: float  # % of gesture runs that did not reach the intent (and hold it)
    impulses: float  # mean impulses to intent over the successes
    wrong: float  # % of gesture runs with a wrong shape, an unasked move or a change undone
    unintended: float  # changes per 100 laps of the disturbance protocols
    success: float  # % that went right, averaged over the gestures (the train/test gap)

    def values(self) -> list[float]:
        return [getattr(self, name) for name in OBJECTIVES]

    def cost(self, weights: Mapping[str, float]) -> float:
        """One number for choosing a point of the front: the weighted sum, with impulses
        counted beyond the first."""
        return sum(weights[name] * (getattr(self, name) - (1.0 if name == "impulses" else 0.0))
                   for name in OBJECTIVES)


def score(outcomes: Sequence[perception.Outcome]) -> Score:
    gestures = [o for o in outcomes if o.trial.kind == "gesture"]
    protocols = [o for o in outcomes if o.trial.kind != "gesture"]
    n = max(len(gestures), 1)
    wins = [o for o in gestures if o.success]
    impulses = (sum(o.impulses for o in wins) / len(wins)) if wins \
        else float(perception.MAX_IMPULSES)
    wrong = sum(bool(o.wrong_shape or o.unasked or o.flip_flops) for o in gestures)
    laps = sum(o.laps for o in protocols)
    changes = sum(o.changes for o in protocols)
    return Score(failures=100.0 * (len(gestures) - len(wins)) / n, impulses=impulses,
                 wrong=100.0 * wrong / n, unintended=100.0 * changes / laps if laps else 0.0,
                 success=_per_gesture_success(gestures))


def _per_gesture_success(gestures: Sequence[perception.Outcome]) -> float:
    """Went right, gesture by gesture, then averaged: the same figure whether a gesture was
    performed 3 times or 12 (--focus), so a train figure compares with a test one."""
    by_name: dict[str, list[bool]] = {}
    for o in gestures:
        by_name.setdefault(o.trial.name, []).append(perception.went_right(o))
    if not by_name:
        return 0.0
    return 100.0 * sum(sum(v) / len(v) for v in by_name.values()) / len(by_name)


def score_of(trial: FrozenTrial) -> Score:
    return Score(**trial.user_attrs["score"])


def measure(rules: Path, program: Program, values: Mapping[str, float],
            trials: Sequence[perception.Trial], plan: Plan,
            pool: Pool) -> tuple[Score, list[perception.Outcome]]:
    """Every run of `trials` on the rule set `values` makes of `rules`."""
    candidate = Candidate.from_folder(rules, program, values)
    calls = [(trial, candidate, plan.backend, plan.seed) for trial in trials]
    outcomes = pool.map(evaluate, calls)
    return score(outcomes), outcomes


def train_trials(gesture_names: Sequence[str], plan: Plan) -> list[perception.Trial]:
    """The train-split runs each candidate is measured on; the long protocol runs first,
    so that the workers finish together."""
    runs = -(-plan.laps // perception.PROTOCOL_LAPS)
    protocol = [perception.Trial(p, p, "train", i) for p in perception.PROTOCOLS
                for i in range(runs)]
    gesture = [perception.Trial("gesture", g, "train", i) for g in gesture_names
               for i in range(plan.performances(g))]
    return protocol + gesture


# ---- the study ---------------------------------------------------------------------------------


def interrupted_in_lock(error: OSError) -> bool:
    """Whether `error` is a Ctrl+C that hit Optuna's journal lock as it was released: the
    lock's cleanup then raises FileNotFoundError for its `.rename` file in place of the
    KeyboardInterrupt (optuna.storages.journal, JournalFileSymlinkLock.release)."""
    return isinstance(error, FileNotFoundError) and str(error.filename or "").endswith(
        ".rename")


def release_stale_lock(out: Path) -> None:
    """The journal's lock left held by a writer stopped inside it (every writer is stopped
    by then: Ctrl+C reaches the whole process group); without this the next read would wait
    out Optuna's grace period."""
    lock = out / (STUDY_FILE + ".lock")
    if lock.is_symlink() or lock.exists():
        lock.unlink()


def open_study(out: Path, program: Program, plan: Plan, rules_digest: str) -> optuna.Study:
    """The study in `out` (resumed if it is there), checked to be one of these rules and
    this plan; a trial left running by an interrupted run is marked failed."""
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    storage = JournalStorage(JournalFileBackend(str(out / STUDY_FILE)))
    study = optuna.create_study(study_name=STUDY_NAME, storage=storage,
                                directions=["minimize"] * len(OBJECTIVES),
                                load_if_exists=True)
    space = {t.label: [t.low, t.high] for t in program.tunables}
    expected = {"plan": plan.key(), "space": space, "rules": rules_digest}
    if not study.trials and "plan" not in study.user_attrs:
        for key, value in expected.items():
            study.set_user_attr(key, value)
    else:
        for key, value in expected.items():
            stored = study.user_attrs.get(key)
            if stored != value:
                raise TuneError(f"{out} holds a study with other "
                                f"{_difference(key, stored, value)}; give another --out to "
                                "start a new study, or the same rules and settings to resume "
                                "this one")
    for trial in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,
                                                          TrialState.WAITING)):
        study._storage.set_trial_state_values(trial._trial_id, TrialState.FAIL)
    return study


def _difference(key: str, stored, given) -> str:
    """What differs between a study on disk and this run, in the user's words."""
    if key == "rules":
        return "rule files (their text, apart from the tunable numbers' values)"
    stored, given = stored or {}, given or {}
    names = sorted(set(stored) | set(given))
    changed = [n for n in names if stored.get(n) != given.get(n)]
    if key == "plan":
        return "settings: " + ", ".join(
            f"--{n.replace('_', '-')} {stored.get(n, 'not given')} "
            f"(now {given.get(n, 'not given')})" for n in changed)
    added = [n for n in changed if n not in stored]
    gone = [n for n in changed if n not in given]
    moved = [n for n in changed if n in stored and n in given]
    parts = [f"{len(added)} number(s) newly marked ({', '.join(added[:3])})" if added else "",
             f"{len(gone)} no longer marked ({', '.join(gone[:3])})" if gone else "",
             "other ranges for " + ", ".join(f"{n} {stored[n]} (now {given[n]})"
                                             for n in moved[:3]) if moved else ""]
    return "tunable numbers: " + "; ".join(p for p in parts if p)


def completed(study: optuna.Study) -> list[FrozenTrial]:
    return study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))


def _sampler(seed: int, done: int) -> optuna.samplers.BaseSampler:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        return optuna.samplers.TPESampler(seed=(seed * 1_000_003 + done) % 2**32,
                                          multivariate=True, n_startup_trials=10)


def run_study(study: optuna.Study, rules: Path, program: Program, plan: Plan,
              trials: Sequence[perception.Trial], pool: Pool, total: int,
              progress: Callable[[int, int, FrozenTrial, FrozenTrial], None] | None = None
              ) -> None:
    """Trials until `total` have completed. The first is the rule set as written."""
    distributions = {t.label: FloatDistribution(t.low, t.high) for t in program.tunables}
    by_label = {t.label: t for t in program.tunables}
    while len(completed(study)) < total:
        done = len(completed(study))
        study.sampler = _sampler(plan.seed, done)
        if done == 0:  # (a first trial an interrupted run left is failed: measure it anew)
            study.enqueue_trial(tn.start_values(program))
        trial = study.ask(distributions)
        values = {label: tn.quantize(by_label[label], trial.params[label])
                  for label in distributions}
        result, _ = measure(rules, program, values, trials, plan, pool)
        trial.set_user_attr("values", values)
        trial.set_user_attr("score", result.__dict__)
        study.tell(trial, result.values())
        if progress is not None:
            frozen = study.trials[trial.number]
            progress(len(completed(study)), total, frozen, chosen(study, plan.weights))


def chosen(study: optuna.Study, weights: Mapping[str, float]) -> FrozenTrial:
    """The point the study picks: the least weighted cost on train (always on the front);
    the earliest trial wins a tie."""
    return min(completed(study), key=lambda t: (score_of(t).cost(weights), t.number))


def pareto(study: optuna.Study) -> list[FrozenTrial]:
    """The trials that no other trial beats on every objective at once."""
    trials = completed(study)
    front = []
    for t in trials:
        mine = t.values
        beaten = any(all(o <= m for o, m in zip(other.values, mine, strict=True))
                     and any(o < m for o, m in zip(other.values, mine, strict=True))
                     for other in trials if other is not t)
        if not beaten:
            front.append(t)
    return front


def rules_digest(rules: Path, program: Program) -> str:
    """The rule files' text, ignoring the tunable numbers' values: a resumed study must be
    about the same rules, but the rules written back by a previous run may be given."""
    blank = tn.rewrite(program, {t.label: t.low for t in program.tunables})
    texts = {f.path.resolve(): f.text for f in program.files}
    texts.update({Path(p).resolve(): text for p, text in blank.items()})
    root = Path(rules).resolve()
    blob = "\0".join(f"{os.path.relpath(p, root)}\0{texts[p]}" for p in sorted(texts))
    return hashlib.sha256(blob.encode()).hexdigest()[:16]

