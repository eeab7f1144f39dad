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
    parser.add_argument("--explain", metavar="CODE",
                        help="explain a code: what it means, a wrong and a right example")
    parser.add_argument("--fix", action="store_true",
                        help="apply the certain fixes (a unit, a single did-you-mean) to the files")
    parser.add_argument("--diff", action="store_true",
                        help="show the certain fixes as a unified diff; change nothing")


def run(args: argparse.Namespace) -> int:
    if args.codes:
        for code, meaning in CODES.items():
            print(f"{code}  {meaning}")
        return 0
    if args.explain:
        from nudge.dsl.explain import explain

        page = explain(args.explain)
        if page is None:
            return _refuse(args, f"no such code '{args.explain}' (see nudge check --codes)")
        print(page)
        return 0
    if not args.paths:
        return _refuse(args, "give at least one rule file or folder")
    from nudge.rules import rules_dir  # the shipped rules: `use` may reach them
    from nudge.runtime.features import rule_inputs

    def check():
        return check_paths(args.paths, roots=[rules_dir()], provided=rule_inputs())

    try:
        result = check()
    except FileNotFoundError as error:
        return _refuse(args, str(error))
    except OSError as error:
        return _refuse(args, f"{error.filename}: {error.strerror}")
    if args.diff:
        return _diff(result)
    if args.fix and _fix(result):
        result = check()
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


def _fixed(result) -> dict[Path, tuple[str, str]]:
    """(old text, new text) of every file a certain fix changes."""
    from nudge.dsl.fixes import apply_edits, certain_fixes

    out = {}
    for path, edits in certain_fixes(result.diagnostics).items():
        old = result.sources.get(path)
        if old is not None:
            new = apply_edits(old, edits)
            if new != old:
                out[path] = (old, new)
    return out


def _diff(result) -> int:
    """The fixes as a unified diff on stdout; exit 1 when there is any (as ruff does)."""
    import difflib

    changes = _fixed(result)
    for path, (old, new) in sorted(changes.items()):
        sys.stdout.writelines(difflib.unified_diff(
            old.splitlines(keepends=True), new.splitlines(keepends=True),
            fromfile=_label("a", path), tofile=_label("b", path)))
    count = len(changes)
    print(f"{count} file{'s' * (count != 1)} would be fixed", file=sys.stderr)
    return 1 if changes else 0


def _label(side: str, path: Path) -> str:
    """git's `a/...` and `b/...` for a relative path; an absolute one as it is."""
    return str(path) if path.is_absolute() else f"{side}/{path}"


def _fix(result) -> bool:
    changes = _fixed(result)
    for path, (_, new) in changes.items():
        path.write_text(new, encoding="utf-8")
    fixes = sum(1 for d in result.diagnostics if d.fix is not None and d.fix.safe
                and d.span.path in changes)
    if changes:
        print(f"fixed {fixes} problem{'s' * (fixes != 1)} in {len(changes)} "
              f"file{'s' * (len(changes) != 1)}", file=sys.stderr)
    return bool(changes)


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
