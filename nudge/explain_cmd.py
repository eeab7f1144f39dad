"""`nudge explain DIR`: for each impulse of a run, its features and what every agent made of it.

"Which rules fired, and by how much" is what users of fuzzy systems ask for most; a run's
`events.jsonl` already holds every evaluation, so this only reads and formats it. Feature
values are shown in the units their rule file declares (degrees for angles, say).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

HELP = "explain a recorded run: each impulse's features and the rules that fired on it"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("run", type=Path, help="a run folder written by `nudge sim --out`")
    parser.add_argument("--rules", type=Path, default=None,
                        help="rule files, for feature units (default: the run's, else shipped)")
    parser.add_argument("--impulse", action="append", default=None, metavar="N|LABEL",
                        help="only this impulse: its number in detection order, or the "
                             "script's name for it (f2, or its label:) (repeatable)")
    parser.add_argument("--agent", action="append", default=None, metavar="NAME",
                        help="only this agent's evaluations and decisions (repeatable)")


def run(args: argparse.Namespace) -> int:
    path = args.run / "events.jsonl"
    if not path.is_file():
        print(f"nudge explain: {path}: no such file (is {args.run} a run folder?)",
              file=sys.stderr)
        return 2
    events = []
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        try:
            events.append(json.loads(line))
        except json.JSONDecodeError as error:
            print(f"nudge explain: {path}:{number}: not JSON ({error.msg})", file=sys.stderr)
            return 1
    if args.agent:
        from nudge.dsl.suggestions import suggest

        start = next((e for e in events if e.get("kind") == "start"), {})
        known = start.get("agents") or sorted({e["agent"] for e in events
                                               if e.get("kind") == "evaluation"})
        for name in args.agent:
            if name not in known:
                print(f"nudge explain: no agent '{name}' in this run{suggest(name, known)}; "
                      f"its agents: {', '.join(known)}", file=sys.stderr)
                return 2
    only = None
    if args.impulse:
        impulses = [e for e in events if e.get("kind") == "impulse"]
        names = {_label(e): e["index"] for e in impulses if _label(e)}
        only = []
        for asked in args.impulse:
            if asked.isdigit():
                only.append(int(asked))
            elif asked in names:
                only.append(names[asked])
            else:
                known = [str(e["index"]) for e in impulses] + sorted(names)
                print(f"nudge explain: no impulse '{asked}' in this run; give a number or a "
                      f"name: {', '.join(known) or 'none detected'}", file=sys.stderr)
                return 2
    units = _units(args.rules, events)
    print("\n".join(explain(events, units, only=only, agents=args.agent)))
    return 0


def _units(rules: Path | None, events: list[dict]) -> dict[str, tuple[str, float]]:
    """feature -> (unit symbol, SI value of one unit), from the rule files."""
    from nudge.dsl import check_paths
    from nudge.dsl.units import parse_unit
    from nudge.rules import rules_dir

    start = next((e for e in events if e.get("kind") == "start"), {})
    given = rules or (Path(start["rules"]) if start.get("rules") not in (None, "shipped")
                      else rules_dir())
    try:
        program = check_paths([given], warnings=False, roots=[rules_dir()]).program
    except FileNotFoundError:
        program = None
    if program is None:
        return {}
    return {name: (f.unit, parse_unit(f.unit).scale) for name, f in program.features.items()
            if f.unit}


def _value(name: str, value, units) -> str:
    if isinstance(value, (int, float)) and name in units:
        unit, scale = units[name]
        return f"{value / scale:.4g} {unit}"
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


def _label(event: dict) -> str | None:
    """The script's name for a detected impulse: its `label:`, else f and its number."""
    return event.get("label") or (f"f{event['script_impulse']}"
                                  if event.get("script_impulse") else None)


def _name(event: dict) -> str:
    """`impulse 2 (f2)`: its place in detection order, and the script's name for it."""
    label = _label(event)
    return f"impulse {event['index']}" + (f" ({label})" if label else "")


def explain(events: list[dict], units: dict, only: list[int] | None = None,
            agents: list[str] | None = None) -> list[str]:
    """The lines of `nudge explain`: `only` these impulses, `agents` these agents."""
    lines: list[str] = []
    evaluations: dict[int, list[dict]] = {}
    for event in events:
        if event.get("kind") == "evaluation":
            evaluations.setdefault(event["impulse"], []).append(event)
    for event in events:
        kind = event.get("kind")
        if kind == "impulse" and (only is None or event["index"] in only):
            x, z = (1000 * v for v in event["point"])
            fx, fz = event["force"]
            lines.append(f"{_name(event)}: {event['t_start']:.2f}-{event['t']:.2f} s "
                         f"at ({x:.0f}, {z:.0f}) mm, mean force ({fx:.1f}, {fz:.1f}) N, "
                         f"|F| {event['magnitude']:.1f} N")
            features = event.get("features", {})
            shown = ", ".join(f"{k} {_value(k, v, units)}" for k, v in sorted(features.items()))
            lines.append(f"  features: {shown}")
            for evaluation in sorted(evaluations.get(event["index"], []),
                                     key=lambda e: e["agent"]):
                if agents is not None and evaluation["agent"] not in agents:
                    continue
                fired = ", ".join(f"{label} {a:.2f}" for label, a in evaluation["fired"])
                change = evaluation["after"] - evaluation["before"]
                lines.append(f"  {evaluation['agent']:<12} {evaluation['before']:+.3f} -> "
                             f"{evaluation['after']:+.3f} ({change:+.3f})  "
                             f"{fired or 'no rule fired'}")
        elif agents is not None and event.get("agent") not in agents:
            continue
        elif kind == "shape" and only is None:
            lines.append(f"=> {event['t']:.2f} s: shape {event['from']} -> {event['to']} "
                         f"({event['agent']} {event['confidence']:.2f} beat "
                         f"{event['holder_confidence']:.2f})")
        elif kind == "param" and only is None:
            how = "reflex" if event["reflex"] else "vote"
            lines.append(f"=> {event['t']:.2f} s: {event['name']} {event['from']:.3f} -> "
                         f"{event['to']:.3f} ({event['agent']}, {how})")
    return lines
