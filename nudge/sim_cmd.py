"""`nudge sim SCRIPT.yaml`: replay an impulse script and write what happened."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from nudge.arguments import seed
from nudge.dsl import NudgeError
from nudge.progress import Progress
from nudge.rule_folders import print_diagnostics
from nudge.run_folders import Signals, refused, write

HELP = "replay an impulse script on a simulated robot and record the run"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("script", type=Path, help="impulse script (YAML)")
    parser.add_argument("--backend", choices=("kinematic", "mujoco"), default=None,
                        help="the plant: the script's choice, else the default")
    parser.add_argument("--out", type=Path, default=None,
                        help="folder for events.jsonl, trace.csv and figure.png")
    parser.add_argument("--seed", type=seed, default=None, help="overrides the script's seed")
    parser.add_argument("--rules", type=Path, default=None,
                        help="folder of rule files (default: the script's, else the shipped)")
    parser.add_argument("--no-plot", action="store_true", help="do not draw figure.png")
    parser.add_argument("--quiet", action="store_true",
                        help="no progress line on stderr (shown on a terminal for runs longer "
                             "than a few seconds)")
    parser.add_argument("--progress", action="store_true",
                        help="show the progress line even when stderr is not a terminal")
    parser.add_argument("--force", action="store_true",
                        help="write into --out even if it holds another script's run or "
                             "other files")


def run(args: argparse.Namespace) -> int:
    from nudge.runtime.paths import RuleRuntimeError
    from nudge.sessions.script import ScriptError, load_script
    from nudge.sessions.session import run_script

    if not args.script.is_file():
        print(f"nudge sim: {args.script}: no such file", file=sys.stderr)
        return 2
    try:
        script = load_script(args.script)
    except ScriptError as error:
        print(f"nudge sim: {error}", file=sys.stderr)
        return 1
    if refused("sim", args.out, script.source, force=args.force):
        return 2
    signals = Signals()
    progress = Progress(script.duration, force=args.progress)
    progress.enabled = progress.enabled and not args.quiet
    try:
        with signals:
            result = run_script(script, base=args.script.parent, backend=args.backend,
                                seed=args.seed, rules=args.rules, out=args.out,
                                progress=progress if progress.enabled else None)
    except NudgeError as error:
        print_diagnostics(error)
        return 1
    except ScriptError as error:
        print(f"nudge sim: {args.script}: {error}", file=sys.stderr)
        return 1
    except RuleRuntimeError as error:  # before the run started: nothing to keep
        print(_rule_error(error), file=sys.stderr)
        return 1
    except FileNotFoundError as error:
        print(f"nudge sim: {error}", file=sys.stderr)
        return 2
    finally:
        progress.close()
    return conclude("sim", args, result, signals)


def conclude(command: str, args: argparse.Namespace, result, signals: Signals) -> int:
    """After a run: its warnings and summary, then the run folder (streamed during the run,
    put in place now) whatever ended it; the exit code says how it ended."""
    for event in result.events.of_kind("adjusted"):  # used, but not as the script said
        print(f"nudge {command}: warning: {event['field']} {event['asked']:g} is adjusted "
              f"to {event['used']:g}: {event['reason']}", file=sys.stderr)
    _warn_undetectable(result)
    _summarise(result)
    if result.interrupted:  # keep what was simulated: a well-formed run folder, cut short
        end = result.events.of_kind("end")[-1]["t"]
        print(f"nudge {command}: interrupted at {end:g} s", file=sys.stderr)
        if args.out is not None:
            result.write(args.out)
            print(f"wrote the run so far to {args.out / 'events.jsonl'} and "
                  f"{args.out / 'trace.csv'}", file=sys.stderr)
        return signals.exit_code
    stopped = result.error is not None or result.fault is not None
    if result.error is not None:  # a rule file stopped the run: keep what it recorded
        print(_rule_error(result.error), file=sys.stderr)
    elif result.fault is not None:  # the plant failed: a bug of ours, but the run is kept
        end = result.events.of_kind("end")[-1]["t"]
        print(f"nudge {command}: internal error: the run stopped at {end:g} s: "
              f"{type(result.fault).__name__}: {result.fault}", file=sys.stderr)
    if stopped:
        if args.out is not None:
            result.write(args.out)
            print(f"wrote the run so far to {args.out / 'events.jsonl'} and "
                  f"{args.out / 'trace.csv'}", file=sys.stderr)
        return 1 if result.error is not None else 3
    if args.out is not None:
        return write(command, args.out, result.write, plot=not args.no_plot)
    return 0


def _warn_undetectable(result) -> None:
    """A stuck reading injected into a noiseless sensor cannot be told from a steady force."""
    if result.network.preprocessing.sensor.noise > 0:
        return
    for k, fault in enumerate(result.script.faults):
        if fault.kind == "stuck":
            print(f"nudge sim: warning: faults.{k}: a stuck reading is found only on a noisy "
                  "sensor, and this one has no noise (give the script a noise: to test it)",
                  file=sys.stderr)


def _rule_error(error) -> str:
    """`path:line:col: message` and the declaration's line, as `nudge check` shows it."""
    text = f"nudge sim: the run stopped: {error.render()}"
    span = error.span
    if span is not None:
        try:
            line = Path(span.path).read_text(encoding="utf-8").splitlines()[span.line - 1]
        except (OSError, IndexError, UnicodeDecodeError):
            return text
        text += f"\n{span.line:>4} | {line}"
    return text


def _summarise(result) -> None:
    events = result.events
    start = events.of_kind("start")[0]
    end = events.of_kind("end")[0]
    print(f"{start['shape']} -> {end['shape']} in {end['t']:g} s "
          f"({start['backend']} backend, seed {start['seed']})")
    for event in events.events:
        if event["kind"] == "shape":
            print(f"  {event['t']:7.2f} s  shape {event['from']} -> {event['to']}")
        elif event["kind"] == "param":
            how = "reflex" if event["reflex"] else "vote"
            print(f"  {event['t']:7.2f} s  {event['name']} {event['from']:.3f} -> "
                  f"{event['to']:.3f} ({event['agent']}, {how})")
        elif event["kind"] == "sensor_fault":
            print(f"  {event['t']:7.2f} s  sensor fault: {event['sensor']} {event['fault']}"
                  + (f", from {event['t_start']:g} s" if event["state"] == "start" else
                     f" ended ({event['reason']}) after {event['duration']:g} s"))
        elif event["kind"] == "protective_stop":
            force = f", {event['force']:g} N" if event["force"] is not None else ""
            print(f"  {event['t']:7.2f} s  protective stop: {event['cause']}{force}")
        elif event["kind"] == "resume":
            print(f"  {event['t']:7.2f} s  resumed after {event['stopped_for']:.2f} s "
                  f"(largest force {event['peak_force']:g} N)")
        elif event["kind"] == "blow":
            print(f"  {event['t']:7.2f} s  blow: {event['peak']:g} N ({event['reason']}), "
                  "not a nudge")
        elif event["kind"] in ("agent_fault", "reconfigure", "reconfigure_failed",
                               "impulse_not_fired", "token"):
            detail = {k: v for k, v in event.items() if k not in ("t", "kind")}
            print(f"  {event['t']:7.2f} s  {event['kind']} {detail}")
    impulses = len(events.of_kind("impulse"))
    print(f"  {impulses} impulse{'s' * (impulses != 1)} detected")
