"""`nudge plot-sets FILE... --out DIR`: draw every feature's fuzzy sets, one PNG each.

Exit codes follow `nudge.cli`: 0 the figures were written (their paths are printed), 1 the
rule files have errors (shown as `nudge check` shows them), 2 a path is missing or the
folder cannot be written.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

HELP = "draw every feature's fuzzy sets over its domain, one PNG per feature"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("paths", nargs="+", type=Path, metavar="PATH",
                        help="rule files or folders (the features they declare are drawn)")
    parser.add_argument("--out", type=Path, metavar="DIR", required=True,
                        help="folder for the PNGs (created if missing)")


def run(args: argparse.Namespace) -> int:
    from nudge.dsl import check_paths
    from nudge.dsl.loader import expand
    from nudge.rules import rules_dir

    try:
        result = check_paths(args.paths, warnings=False, roots=[rules_dir()])
        asked = {p.resolve() for p in expand(args.paths)}
    except FileNotFoundError as error:
        print(f"nudge plot-sets: {error}", file=sys.stderr)
        return 2
    if result.program is None:
        for diagnostic in result.errors:
            print(diagnostic.render(result.sources.get(diagnostic.span.path)), file=sys.stderr)
        return 1
    from nudge.dsl.set_plots import draw_sets  # matplotlib only for this command

    features = [f for f in result.program.features.values()
                if f.decl.span.path.resolve() in asked]
    try:
        written = draw_sets(features, args.out)
    except OSError as error:
        print(f"nudge plot-sets: {error.filename or args.out}: {error.strerror or error}",
              file=sys.stderr)
        return 2
    for path in written:
        print(path)
    if not written:  # say so: an empty folder and exit 0 would look like a success
        declared = ", ".join(sorted(f.name for f in features)) or "none"
        print(f"nudge plot-sets: no fuzzy sets to draw in {', '.join(map(str, args.paths))} "
              f"(features declared there: {declared}; a feature without sets, or with "
              "categorical values, has nothing to plot; its sets may be in features.nudge)",
              file=sys.stderr)
        return 1
    return 0
