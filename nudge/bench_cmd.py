"""`nudge bench perception`: measure a rule set against a population of simulated operators."""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

from nudge.arguments import seed

HELP = "measure how well rules read operators: nudge bench perception"
DEFAULT_TRIALS = 16  # performances of each gesture per split
DEFAULT_LAPS = 1000  # laps of each disturbance protocol per split


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="bench", metavar="BENCH", required=True)
    p = sub.add_parser("perception", help="gestures and disturbances, per transition",
                       description="Replays every gesture of the rules folder's "
                       "gesture files (gestures.yaml, *.gestures.yaml; else the shipped "
                       "ones) performed by a population of operators, and the disturbance "
                       "protocols (sensor noise, bumps, a resting hand), and prints one "
                       "table.")
    p.add_argument("--rules", type=Path, default=None,
                   help="folder of rule files (default: the shipped ones)")
    p.add_argument("--variant", default=None,
                   help="a named rule variant instead of --rules (paper: the rules as "
                        "first written from the report)")
    p.add_argument("--backend", choices=("kinematic", "mujoco"), default="kinematic")
    p.add_argument("--split", choices=("train", "test", "all"), default="test",
                   help="which operators: tune on train, report test (default)")
    p.add_argument("--trials", type=int, default=DEFAULT_TRIALS,
                   help=f"performances of each gesture per split (default {DEFAULT_TRIALS})")
    p.add_argument("--laps", type=int, default=DEFAULT_LAPS,
                   help=f"laps of each disturbance protocol per split (default {DEFAULT_LAPS};"
                        " 0 leaves them out)")
    p.add_argument("--gesture", action="append", default=None, metavar="NAME",
                   help="only this gesture (repeatable; a substring of its name)")
    p.add_argument("--seed", type=seed, default=0, help="the operator population's seed")
    p.add_argument("--workers", type=int, default=None,
                   help="worker processes (default: the machine's cores)")
    p.add_argument("--without", action="append", default=[], metavar="AGENT",
                   help="leave an agent out (repeatable), e.g. confusion")
    p.add_argument("--ablate", action="append", default=[], choices=("reflexes", "floor"),
                   help="take a mechanism out: every reflex rule, or every floor")
    p.add_argument("--keep", type=Path, default=None, metavar="DIR",
                   help="write the run folder of every trial that went wrong into DIR, "
                        "for nudge explain and nudge plot")
    p.add_argument("--json", type=Path, default=None, metavar="OUT",
                   help="write the table and every trial's outcome as JSON")


def run(args: argparse.Namespace) -> int:
    from nudge.lab import perception

    from .rule_folders import Refused, chosen_folder, setup_and_gestures

    if args.trials < 0 or args.laps < 0 or args.seed < 0:
        print("nudge bench: --trials, --laps and --seed must not be negative", file=sys.stderr)
        return 2
    try:
        rules = chosen_folder("bench", args.rules, args.variant)
        setup, gestures = setup_and_gestures("bench", rules, backend=args.backend,
                                             seed=args.seed, mechanisms=args.ablate,
                                             without=args.without)
    except Refused as refused:
        return refused.code
    if args.gesture:
        gestures = tuple(g for g in gestures if any(w in g.name for w in args.gesture))
        if not gestures:
            print("nudge bench: no gesture matches --gesture", file=sys.stderr)
            return 2
    splits = ["train", "test"] if args.split == "all" else [args.split]
    runs = -(-args.laps // perception.PROTOCOL_LAPS)
    trials = perception.trials_for(gestures, splits, args.trials, runs)
    workers = args.workers or os.cpu_count() or 1
    started = time.perf_counter()
    outcomes = perception.run_trials(trials, setup, workers=workers,
                                     progress=_progress(sys.stderr))
    took = time.perf_counter() - started
    for split in splits:
        part = [o for o in outcomes if o.trial.split == split]
        rows = perception.summarise(part, gestures)
        title = (f"perception on the {split} split: {args.trials} performances of each "
                 f"gesture, {runs * perception.PROTOCOL_LAPS} laps of each protocol, "
                 f"{args.backend} backend, seed {args.seed}, rules {_name(args, rules)}, "
                 f"gestures of {_gesture_source(setup)}"
                 + (f", without {', '.join(args.without + args.ablate)}"
                    if args.without or args.ablate else ""))
        print(perception.render_table(rows, title=title))
        print()
    if len(splits) == 2:
        print(_gap(outcomes, perception))
    if args.keep is not None:
        bad = [o.trial for o in outcomes if not perception.went_right(o)]
        for trial in bad:
            perception.run_trial(trial, setup, keep=args.keep / perception.trial_name(trial))
        print(f"kept {len(bad)} run(s) that went wrong in {args.keep}/ (see nudge explain)")
    simulated = sum(o.laps * o.period for o in outcomes)
    print(f"{len(trials)} runs, {simulated:.0f} s simulated in {took:.0f} s on {workers} "
          f"worker(s): {simulated / took:.0f}x real time")
    if args.json is not None:
        payload = {"setup": {"rules": _name(args, rules), "backend": args.backend,
                             "seed": args.seed, "trials": args.trials, "laps": args.laps,
                             "without": args.without, "ablate": args.ablate},
                   "splits": {s: perception.rows_json(perception.summarise(
                       [o for o in outcomes if o.trial.split == s], gestures))
                       for s in splits},
                   "outcomes": [perception.outcome_json(o) for o in outcomes]}
        try:
            args.json.write_text(json.dumps(payload, indent=1) + "\n", encoding="utf-8")
        except OSError as error:
            print(f"nudge bench: cannot write {args.json}: {error}", file=sys.stderr)
            return 2
    return 0


def _gap(outcomes, perception) -> str:
    """Train against test success over every gesture: a gap is overfitting, a defect."""
    share = {}
    for split in ("train", "test"):
        part = [o for o in outcomes if o.trial.split == split and o.trial.kind == "gesture"]
        share[split] = 100.0 * sum(o.success for o in part) / max(len(part), 1)
    gap = share["train"] - share["test"]
    verdict = "within" if abs(gap) <= 2.0 else "OVER"
    return (f"success over every gesture: train {share['train']:.1f} %, test "
            f"{share['test']:.1f} %, a gap of {gap:+.1f} points ({verdict} the 2 points "
            f"allowed)\n")


def _gesture_source(setup) -> str:
    from nudge.rules import rules_dir

    if Path(setup.gestures) == rules_dir().resolve():
        return "the shipped rules"
    return "the rules folder" if setup.gestures == setup.rules else setup.gestures


def _name(args: argparse.Namespace, rules: Path | None) -> str:
    if args.variant:
        return f"variant {args.variant}"
    return str(rules) if rules is not None else "shipped"


def _progress(stream):
    """A one-line progress bar on a terminal; nothing when the output is a file."""
    if not stream.isatty():
        return None
    started = time.perf_counter()

    def show(done: int, total: int) -> None:
        width = 30
        filled = int(width * done / total)
        left = (time.perf_counter() - started) * (total - done) / max(done, 1)
        stream.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{total} runs, "
                     f"about {left:.0f} s left ")
        if done == total:
            stream.write("\n")
        stream.flush()

    return show
