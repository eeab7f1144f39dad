"""`nudge check PATH...`: lint rule files like ruff or mypy would."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from nudge.dsl import CODES, check_paths

HELP = "check rule files: syntax, names, units, values, and rules that can never fire"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("paths", nargs="*", type=Path, metavar="PATH",
                        help="rule files or folders of them (*.nudge)")
    parser.add_argument("--format", choices=("text", "json"), default="text",
                        help="text for people (default), json for editors and scripts")
    parser.add_argument("--strict", action="store_true", help="warnings fail the check too")
    parser.add_argument("--codes", action="store_true", help="list every diagnostic code")


def run(args: argparse.Namespace) -> int:
    if args.codes:
        for code, meaning in CODES.items():
            print(f"{code}  {meaning}")
        return 0
    if not args.paths:
        return _refuse(args, "give at least one rule file or folder")
    from nudge.rules import rules_dir  # the shipped rules: `use` may reach them
    from nudge.runtime.features import rule_inputs

    try:
        result = check_paths(args.paths, roots=[rules_dir()], provided=rule_inputs())
    except FileNotFoundError as error:
        return _refuse(args, str(error))
    except OSError as error:
        return _refuse(args, f"{error.filename}: {error.strerror}")
    if args.format == "json":
        json.dump([d.to_json() for d in result.diagnostics], sys.stdout, indent=2)
        print()
    else:
        for diagnostic in result.diagnostics:
            print(diagnostic.render(result.sources.get(diagnostic.span.path)))
        files = len(result.sources)
        errors, warnings = len(result.errors), len(result.warnings)
        summary = f"{files} file{'s' * (files != 1)} checked: "
        summary += f"{errors} error{'s' * (errors != 1)}, {warnings} warning{'s' * (warnings != 1)}"
        print(summary, file=sys.stderr)
    failed = bool(result.errors) or (args.strict and bool(result.warnings))
    return 1 if failed else 0


def _refuse(args: argparse.Namespace, message: str) -> int:
    """Exit 2 with the message: on stderr, and with --format json also as a JSON list of
    one diagnostic-shaped object on stdout, so that a tool reading the output gets JSON."""
    print(f"nudge check: {message}", file=sys.stderr)
    if args.format == "json":
        json.dump([{"filename": None, "location": None, "end_location": None,
                    "code": "usage", "message": message, "severity": "error"}],
                  sys.stdout, indent=2)
        print()
    return 2
