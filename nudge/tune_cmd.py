"""`nudge tune`: fit a rule set's marked numbers to the perception benchmark's train split."""

from __future__ import annotations

import argparse
import shutil
import sys
import time
from pathlib import Path

from nudge.arguments import seed

HELP = "fit the numbers a rule set marks 'tune [low, high]' to simulated operators"
DEFAULT_TRIALS = 180  # about 50 minutes on 2 cores for the paper rules (docs/tuning.md)
DEFAULT_PER_GESTURE = 3
DEFAULT_LAPS = 100
DEFAULT_PER_FOCUS = 12
DEFAULT_TEST_TRIALS = 16  # as `nudge bench perception`
DEFAULT_TEST_LAPS = 1000


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.description = (
        "Searches the numbers that RULES marks 'tune [low, high]' with Optuna, measuring "
        "each candidate on the perception benchmark's train split, four objectives at once "
        "(failures, impulses to intent, wrong switches, unintended changes under the "
        "disturbance protocols). Writes to --out the chosen rule set (a copy of RULES with "
        "only the tuned numbers changed), the Pareto front (pareto.md, pareto.png), a report "
        "with the test-split figures of the chosen and the starting point, and the study "
        "itself: the same command again resumes it.")
    parser.add_argument("rules", type=Path, nargs="?", metavar="RULES",
                        help="folder of rule files with numbers marked 'tune [low, high]'")
    parser.add_argument("--variant", default=None,
                        help="a named rule variant instead of RULES (paper: the rules as first "
                             "written from the report, with their numbers marked)")
    parser.add_argument("--out", type=Path, required=True, metavar="DIR",
                        help="where the study, the tuned rules and the report go (resumed "
                             "if it holds a study)")
    parser.add_argument("--trials", type=int, default=DEFAULT_TRIALS,
                        help=f"trials to complete in all, counting any resumed "
                             f"(default {DEFAULT_TRIALS})")
    parser.add_argument("--split", choices=("train",), default="train",
                        help="the operators each trial is measured on: train only; the test "
                             "split is read once, at the end")
    parser.add_argument("--backend", choices=("kinematic", "mujoco"), default="kinematic")
    parser.add_argument("--workers", type=int, default=None,
                        help="local worker processes (default: the machine's cores)")
    parser.add_argument("--ray", default=None, metavar="ADDRESS",
                        help="run on a Ray cluster at ADDRESS ('auto': the one this machine "
                             "belongs to, else a local one); needs the 'ray' extra")
    parser.add_argument("--seed", type=seed, default=0,
                        help="seeds both the operators and the search")
    parser.add_argument("--per-gesture", type=int, default=DEFAULT_PER_GESTURE,
                        help="train performances of each gesture per trial "
                             f"(default {DEFAULT_PER_GESTURE})")
    parser.add_argument("--focus", action="append", default=[], metavar="GESTURE",
                        help="perform this gesture more often in every trial (repeatable; a "
                             "substring of its name): a new shape's gesture, say")
    parser.add_argument("--per-focus", type=int, default=DEFAULT_PER_FOCUS,
                        help="train performances of each focused gesture per trial "
                             f"(default {DEFAULT_PER_FOCUS})")
    parser.add_argument("--laps", type=int, default=DEFAULT_LAPS,
                        help=f"train laps of each disturbance protocol per trial "
                             f"(default {DEFAULT_LAPS}; 0 leaves them out)")
    parser.add_argument("--test-trials", type=int, default=DEFAULT_TEST_TRIALS,
                        help="test performances of each gesture for the final figures "
                             f"(default {DEFAULT_TEST_TRIALS}; 0 reads no test)")
    parser.add_argument("--test-laps", type=int, default=DEFAULT_TEST_LAPS,
                        help=f"test laps of each protocol (default {DEFAULT_TEST_LAPS})")
    parser.add_argument("--weights", default=None, metavar="NAME=W,...",
                        help="how the chosen point weighs the objectives (default "
                             "failures=1,impulses=10,wrong=1,unintended=5)")


def run(args: argparse.Namespace) -> int:
    from nudge.lab import perception, tuning
    from nudge.lab.pools import make_pool

    from .rule_folders import Refused, chosen_folder, setup_and_gestures

    problem = _usage_problem(args)
    if problem:
        print(f"nudge tune: {problem}", file=sys.stderr)
        return 2
    try:
        weights = _weights(args.weights, tuning.DEFAULT_WEIGHTS)
    except ValueError as error:
        print(f"nudge tune: --weights: {error}", file=sys.stderr)
        return 2
    try:
        rules = chosen_folder("tune", args.rules, args.variant)
        setup, gestures = setup_and_gestures("tune", rules, backend=args.backend,
                                             seed=args.seed)
    except Refused as refused:
        return refused.code
    program = perception.program_of(setup)
    if not program.tunables:
        print(f"nudge tune: no number in {rules} is marked for tuning; write "
              "'tune [low, high]' after the numbers that may move, for example "
              "'excite 0.3 tune [0.1, 0.6]'", file=sys.stderr)
        return 2
    out = args.out
    problem = _out_problem(out, rules)
    if problem:
        print(f"nudge tune: --out {out}: {problem}", file=sys.stderr)
        return 2
    out.mkdir(parents=True, exist_ok=True)
    unmatched = [w for w in args.focus if not any(w in g.name for g in gestures)]
    if unmatched:
        print(f"nudge tune: --focus {unmatched[0]!r} matches no gesture; the gestures: "
              f"{'; '.join(g.name for g in gestures)}", file=sys.stderr)
        return 2
    plan = tuning.Plan(backend=args.backend, seed=args.seed, per_gesture=args.per_gesture,
                       laps=args.laps, weights=weights, focus=tuple(args.focus),
                       per_focus=args.per_focus)
    focused = [g.name for g in gestures if plan.focused(g.name)]
    try:
        study = tuning.open_study(out, program, plan, tuning.rules_digest(rules, program))
    except tuning.TuneError as error:
        print(f"nudge tune: {error}", file=sys.stderr)
        return 2
    train = tuning.train_trials([g.name for g in gestures], plan)
    try:
        pool = make_pool(args.workers, args.ray)
    except (RuntimeError, ConnectionError) as error:
        print(f"nudge tune: {error}", file=sys.stderr)
        return 2
    resumed = len(tuning.completed(study))
    where = f"Ray ({pool.workers} CPUs)" if args.ray else f"{pool.workers} worker(s)"
    print(f"tuning {len(program.tunables)} numbers of {_name(args, rules)} on {len(train)} "
          f"train runs a trial, {where}" + (f"; resuming after {resumed} trial(s)"
                                            if resumed else ""), file=sys.stderr)
    if focused:
        print(f"focused ({plan.performances(focused[0])} performances each): "
              f"{'; '.join(focused)}", file=sys.stderr)
    if resumed >= args.trials:
        print(f"the study already has {resumed} trials (--trials {args.trials}): none to run; "
              "writing its files again", file=sys.stderr)
    started = time.perf_counter()
    interrupted = False
    try:
        tuning.run_study(study, rules, program, plan, train, pool, args.trials,
                         progress=_progress(sys.stderr, weights, resumed, started, plan.laps))
    except KeyboardInterrupt:
        interrupted = True
    except FileNotFoundError as error:  # Ctrl+C inside Optuna's lock comes out as this
        if not tuning.interrupted_in_lock(error):
            raise
        interrupted = True
        tuning.release_stale_lock(out)
    if interrupted:
        print("\nnudge tune: interrupted; every completed trial is kept in "
              f"{out / tuning.STUDY_FILE}: the same command goes on from there",
              file=sys.stderr)
    took = time.perf_counter() - started
    try:
        if not tuning.completed(study):
            return 130 if interrupted else 1
        code = _finish(args, rules, program, study, plan, gestures, pool, out, interrupted)
    finally:
        pool.close()
    ran = len(tuning.completed(study)) - resumed
    if ran:
        print(f"{ran} trial(s) in {took:.0f} s on {where}: {took / ran:.1f} s a trial",
              file=sys.stderr)
    return 130 if interrupted else code


def _finish(args, rules, program, study, plan, gestures, pool, out, interrupted) -> int:
    from nudge.dsl import tunables as tn
    from nudge.lab import perception, tune_report, tuning

    trials = tuning.completed(study)
    start = trials[0]  # the rules as given: enqueued first
    best = tuning.chosen(study, plan.weights)
    front = tuning.pareto(study)
    target = out / "rules"
    if target.exists():
        shutil.rmtree(target)
    changed = tn.write_tuned(program, best.user_attrs["values"], rules, target)
    figures = {"start": tune_report.Figures(tuning.score_of(start)),
               "chosen": tune_report.Figures(tuning.score_of(best))}
    test_plan = None
    if not interrupted and args.test_trials > 0:
        runs = -(-args.test_laps // perception.PROTOCOL_LAPS)
        test = perception.trials_for(gestures, ["test"], args.test_trials, runs)
        print(f"reading the test split once: {len(test)} runs for each of the starting and "
              "the chosen point", file=sys.stderr)
        for who, trial in (("start", start), ("chosen", best)):
            score, outcomes = tuning.measure(rules, program, trial.user_attrs["values"], test,
                                             plan, pool)
            figures[who].test = score
            figures[who].test_rows = perception.summarise(outcomes, gestures)
        test_plan = (f"Test split: {args.test_trials} performances of every gesture and "
                     f"{runs * perception.PROTOCOL_LAPS} laps of each protocol, read once, "
                     "after the search.")
    warning = tune_report.gap_warning(figures["chosen"].train, figures["chosen"].test)
    units = {t.label: t.unit or "" for t in program.tunables}
    ranges = {t.label: [t.low, t.high] for t in program.tunables}
    moved = tune_report.moved_numbers(start, best, ranges)
    title = (f"nudge tune {_name(args, rules)}: {len(trials)} trials, {len(front)} on the "
             f"front (train split, seed {plan.seed})")
    tune_report.pareto_plot(trials, front, start, best, plan.weights, out / "pareto.png",
                            title)
    (out / "pareto.md").write_text(
        f"# Pareto front\n\n{title}. Objectives on the train runs each trial was measured "
        "on; cost is the weighted sum the chosen point minimises.\n\n"
        + tune_report.pareto_table(front, start, best, plan.weights) + "\n", encoding="utf-8")
    text = tune_report.report_markdown(
        rules=_name(args, rules), plan=plan.key(), trials=len(trials), front=len(front),
        start=start, best=best, figures=figures, moved=moved, units=units, weights=plan.weights,
        test_plan=test_plan, warning=warning)
    (out / "report.md").write_text(text, encoding="utf-8")
    tune_report.report_json(out / "report.json", rules=_name(args, rules), plan=plan.key(),
                            weights=dict(plan.weights), trials=len(trials),
                            chosen=best.number, start=start.number,
                            front=[t.number for t in front], figures=figures,
                            values=best.user_attrs["values"],
                            moved=[list(m) for m in moved])
    print(text)
    print(f"chosen rules in {target}/ ({len(changed)} file(s) changed); the front in "
          f"{out / 'pareto.md'} and {out / 'pareto.png'}; the study in "
          f"{out / tuning.STUDY_FILE}")
    if warning:
        print(f"nudge tune: warning: {warning}", file=sys.stderr)
    return 0


def _usage_problem(args: argparse.Namespace) -> str | None:
    if (args.rules is None) == (args.variant is None):
        return "give RULES (a folder) or --variant NAME, not both and not neither"
    for name in ("trials", "per_gesture", "per_focus", "laps", "test_trials", "test_laps",
                 "seed"):
        if getattr(args, name) < 0:
            return f"--{name.replace('_', '-')} must not be negative"
    if args.trials < 1:
        return "--trials must be at least 1"
    if args.per_gesture < 1:
        return "--per-gesture must be at least 1"
    if args.workers is not None and args.workers < 1:
        return "--workers must be at least 1"
    if args.per_focus != DEFAULT_PER_FOCUS and not args.focus:
        return "--per-focus says how often the --focus gestures are performed; give --focus"
    return None


def _out_problem(out: Path, rules: Path) -> str | None:
    """A folder to start a study in, or one that holds a study to resume; never a file, and
    never a folder of something else (it would be mixed with the study's files), nor one that
    holds RULES (its `rules/` is replaced at the end)."""
    from nudge.lab.tuning import STUDY_FILE

    if out.resolve() == rules.resolve() or out.resolve() in rules.resolve().parents:
        return f"holds the rules being tuned ({rules}); copy them elsewhere first"
    if rules.resolve() in out.resolve().parents:
        return (f"lies inside the rules being tuned ({rules}): the tuned copy would become "
                "part of them; give a folder outside")
    if out.exists() and not out.is_dir():
        return "is a file, not a folder"
    for parent in out.parents:
        if parent.exists():
            if not parent.is_dir():
                return f"{parent} is a file, not a folder"
            break
    if out.is_dir() and any(out.iterdir()) and not (out / STUDY_FILE).is_file():
        return f"holds other files and no study ({STUDY_FILE}); give a new or empty folder"
    return None


def _weights(text: str | None, defaults: dict[str, float]) -> dict[str, float]:
    weights = dict(defaults)
    if text is None:
        return weights
    if not text.strip():
        raise ValueError("give NAME=W pairs, such as impulses=5,unintended=20")
    given: set[str] = set()
    for part in text.split(","):
        name, _, value = part.partition("=")
        name = name.strip()
        if name in given:
            raise ValueError(f"{name} is given twice")
        given.add(name)
        if name not in defaults:
            raise ValueError(f"unknown objective '{name}'; the objectives: "
                             f"{', '.join(defaults)}")
        try:
            weights[name] = float(value)
        except ValueError:
            raise ValueError(f"'{part}' needs a number after '='") from None
        if not weights[name] >= 0 or weights[name] == float("inf"):
            raise ValueError(f"the weight of {name} must be a finite number >= 0")
    return weights


def _name(args: argparse.Namespace, rules: Path) -> str:
    return f"variant {args.variant}" if args.variant else str(rules)


def _progress(stream, weights, resumed: int, started: float, laps: int):
    """A line per trial: how many are done, this trial's scores and the best so far. On a
    terminal the line is redrawn in place."""
    from nudge.lab.tuning import score_of

    tty = stream.isatty()

    def show(done: int, total: int, last, best) -> None:
        width = 24
        filled = int(width * done / max(total, 1))
        per = (time.perf_counter() - started) / max(done - resumed, 1)
        b = score_of(best)
        unintended = f"{b.unintended:.2f} per 100 laps" if laps else "no protocol laps"
        line = (f"[{'#' * filled}{'.' * (width - filled)}] {done}/{total} trials; best "
                f"#{best.number}: failures {b.failures:.1f} %, {b.impulses:.2f} impulses, "
                f"wrong {b.wrong:.1f} %, {unintended}; "
                f"~{per * (total - done) / 60:.0f} min left")
        stream.write(("\r" + line + " ") if tty else line + "\n")
        if tty and done == total:
            stream.write("\n")
        stream.flush()

    return show
