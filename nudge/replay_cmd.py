"""`nudge replay LOG.csv`: run the network over a recorded force/torque log."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from nudge.arguments import seed
from nudge.dsl import NudgeError
from nudge.rule_folders import print_diagnostics
from nudge.run_folders import Signals, refused

HELP = "run the network over a recorded force/torque log and record what it decided"

EPILOG = """\
LOG is a CSV file with a header: t [s]; the force on the tool [N] as fx, fy, fz (world) or
fx, fz (path plane); the tool tip's position [m] as px, py, pz (world) or x, z (path plane);
optionally its velocity as vx, vy, vz or vx, vz. A nudge run's trace.csv is one: replayed
from its run folder, the start (shape, parameters, period, rules) is read from the run's
events.jsonl. LOG may also be a ROS 2 bag (SQLite or MCAP; the `bags` extra) with a
WrenchStamped and a PoseStamped (or PointStamped) topic. See docs/engine.md."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.epilog = EPILOG
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    parser.add_argument("log", type=Path,
                        help="the force/torque log: CSV, or a ROS 2 bag (folder, .mcap, .db3)")
    parser.add_argument("--wrench-topic", default=None, metavar="TOPIC",
                        help="a bag's WrenchStamped topic (default: the only one)")
    parser.add_argument("--pose-topic", default=None, metavar="TOPIC",
                        help="a bag's PoseStamped or PointStamped topic of the tool tip "
                             "(default: the only one)")
    parser.add_argument("--start", default=None, metavar="SHAPE",
                        help="the family the robot was on (default: the run's, beside LOG)")
    parser.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                        help="a starting parameter [SI], e.g. width=0.3 (repeatable)")
    parser.add_argument("--period", type=float, default=None, help="lap time [s] (default 8)")
    parser.add_argument("--rules", type=Path, default=None, help="folder of rule files")
    parser.add_argument("--origin", type=float, nargs=3, default=None, metavar=("X", "Y", "Z"),
                        help="the path plane's origin in the log's world frame [m]")
    parser.add_argument("--x-axis", type=float, nargs=3, default=None, metavar=("X", "Y", "Z"),
                        help="the plane's x axis (the operator's right), a unit vector")
    parser.add_argument("--z-axis", type=float, nargs=3, default=None, metavar=("X", "Y", "Z"),
                        help="the plane's z axis (up), a unit vector")
    parser.add_argument("--seed", type=seed, default=0, help="of the agents' jitter (none)")
    parser.add_argument("--out", type=Path, default=None,
                        help="folder for events.jsonl, trace.csv and figure.png")
    parser.add_argument("--no-plot", action="store_true", help="do not draw figure.png")
    parser.add_argument("--force", action="store_true",
                        help="write into --out even if it holds another run or other files")


def run(args: argparse.Namespace) -> int:
    from pydantic import ValidationError

    from nudge.runtime.paths import RuleRuntimeError
    from nudge.runtime.plane import DEFAULT_FRAME, PlaneFrame
    from nudge.sessions.bag_log import is_bag, read_bag
    from nudge.sessions.log_replay import LogError, LogPlant, read_log, run_start
    from nudge.sessions.script import Script, ScriptError, Start
    from nudge.sessions.session import run_script

    from .sim_cmd import _rule_error, conclude

    bag = is_bag(args.log)
    if args.log.is_dir() and not bag:
        print(f"nudge replay: {args.log}: is a folder but not a ROS 2 bag (no metadata.yaml); "
              "give the log file (a run's trace.csv, say)", file=sys.stderr)
        return 2
    if not args.log.exists():
        print(f"nudge replay: {args.log}: no such file", file=sys.stderr)
        return 2
    try:
        frame = PlaneFrame(tuple(args.origin or DEFAULT_FRAME.origin),
                           tuple(args.x_axis or DEFAULT_FRAME.x_axis),
                           tuple(args.z_axis or DEFAULT_FRAME.z_axis))
        log = read_bag(args.log, wrench_topic=args.wrench_topic, pose_topic=args.pose_topic,
                       frame=frame) if bag else read_log(args.log, frame=frame)
        params = _params(args.param)
    except (LogError, ValueError) as error:
        print(f"nudge replay: {error}", file=sys.stderr)
        return 1
    recorded = run_start(args.log) or {}
    if recorded.get("input") == "trackball":
        print(f"nudge replay: {args.log}: that run read a trackball, and its trace holds the "
              "force on the tool, not the device's reading: there is nothing to replay",
              file=sys.stderr)
        return 1
    shape = args.start or recorded.get("shape")
    if shape is None:
        print(f"nudge replay: {args.log}: no run beside it says which family the robot was "
              "on; give --start SHAPE (and --param, --period as they were)", file=sys.stderr)
        return 2
    if args.start is None:
        params = {**recorded.get("params", {}), **params}
    rules = args.rules
    if rules is None and recorded.get("rules", "shipped") != "shipped" and args.start is None:
        rules = Path(recorded["rules"])
    period = args.period if args.period is not None else recorded.get("period", 8.0)
    try:
        script = Script(start=Start(shape=shape, **params), period=period,
                        duration=log.duration, seed=args.seed)
    except ValidationError as error:  # the options' fields, as the user gave them
        for problem in error.errors():
            where = ".".join(str(p) for p in problem["loc"])
            option = {"duration": f"{args.log}: its length ({log.duration:g} s)",
                      "period": "--period"}.get(where, f"--start/--param {where}".strip())
            print(f"nudge replay: {option}: {problem['msg']}", file=sys.stderr)
        return 1
    script._source = str(args.log)
    if refused("replay", args.out, script.source, force=args.force):
        return 2
    signals = Signals()
    try:
        with signals:
            result = run_script(script, backend="replay", rules=rules, out=args.out,
                                plant=lambda network, operator, s, seed: LogPlant(
                                    network.board, log))
    except NudgeError as error:
        print_diagnostics(error)
        return 1
    except ScriptError as error:
        print(f"nudge replay: {error}", file=sys.stderr)
        return 1
    except RuleRuntimeError as error:
        print(_rule_error(error).replace("nudge sim", "nudge replay"), file=sys.stderr)
        return 1
    except FileNotFoundError as error:
        print(f"nudge replay: {error}", file=sys.stderr)
        return 2
    return conclude("replay", args, result, signals)


def _params(given: list[str]) -> dict[str, float]:
    params = {}
    for item in given:
        name, sep, value = item.partition("=")
        try:
            params[name.strip()] = float(value)
        except ValueError:
            raise ValueError(f"--param {item!r}: write NAME=VALUE with a number in SI units, "
                             "e.g. width=0.3") from None
        if not sep or not name.strip():
            raise ValueError(f"--param {item!r}: write NAME=VALUE, e.g. width=0.3")
    return params
