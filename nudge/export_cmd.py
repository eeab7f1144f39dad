"""`nudge export --format fll RULES`: a rules folder's agents in another tool's language.

Only FLL (FuzzyLite Language) for now: one engine per agent, the per-impulse part of it
(nudge.dsl.fll says what maps and what stays outside). Exit codes follow `nudge.cli`: 0
written, 1 the rule files have errors or an agent cannot be expressed, 2 a path is missing
or cannot be written.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

HELP = "export each agent's per-impulse rules as a FuzzyLite Language (FLL) engine"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("rules", type=Path, metavar="RULES",
                        help="a rule file or a folder of them")
    parser.add_argument("--format", choices=("fll",), default="fll",
                        help="the language to write (fll: FuzzyLite Language)")
    parser.add_argument("--out", type=Path, metavar="DIR", default=None,
                        help="write AGENT.fll for each agent into DIR (default: all to stdout)")
    parser.add_argument("--agent", action="append", default=None, metavar="NAME",
                        help="only this agent (repeatable)")


def run(args: argparse.Namespace) -> int:
    from nudge.dsl import NudgeError, load_program
    from nudge.dsl.fll import ExportError, export_agent
    from nudge.dsl.suggestions import suggest
    from nudge.rule_folders import print_diagnostics
    from nudge.rules import rules_dir

    if not args.rules.exists():
        print(f"nudge export: {args.rules}: no such file or folder", file=sys.stderr)
        return 2
    try:
        program = load_program([args.rules], roots=[rules_dir()])
    except NudgeError as error:
        print_diagnostics(error)
        return 1
    names = list(program.agents)
    if not names:
        print(f"nudge export: {args.rules}: the rule files declare no agent", file=sys.stderr)
        return 1
    for name in args.agent or ():
        if name not in program.agents:
            print(f"nudge export: no agent '{name}'{suggest(name, names)}; the rules "
                  f"declare: {', '.join(sorted(names))}", file=sys.stderr)
            return 2
    chosen = [n for n in names if args.agent is None or n in args.agent]
    try:
        texts = {n: export_agent(program.agents[n], program.features) for n in chosen}
    except ExportError as error:
        print(f"nudge export: {error}", file=sys.stderr)
        return 1
    if args.out is None:
        sys.stdout.write("\n".join(texts.values()))
        return 0
    try:
        args.out.mkdir(parents=True, exist_ok=True)
        for name, text in texts.items():
            (args.out / f"{name}.fll").write_text(text, encoding="utf-8")
    except OSError as error:
        print(f"nudge export: {error.filename or args.out}: {error.strerror or error}",
              file=sys.stderr)
        return 2
    print(f"wrote {len(texts)} engine{'s' * (len(texts) != 1)} to {args.out}: "
          + ", ".join(f"{n}.fll" for n in texts))
    return 0
