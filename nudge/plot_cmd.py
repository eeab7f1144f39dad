"""`nudge plot DIR [--out FILE]`: draw a run folder written by `nudge sim --out DIR`.

Exit codes follow `nudge.cli`: 0 the figure was written (its path is printed), 1 a run file
is malformed (the message names the file and line), 2 the folder or one of its files is
missing, the figure's extension is not .png, .pdf or .svg, or it cannot be written.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

HELP = "draw a run folder (events.jsonl, trace.csv) as one figure: PNG, PDF or SVG"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("run_dir", type=Path, metavar="DIR",
                        help="run folder written by `nudge sim --out DIR`")
    parser.add_argument("--out", type=Path, metavar="FILE", default=None,
                        help="the figure to write, .png, .pdf or .svg (default: DIR/figure.png)")


def run(args: argparse.Namespace) -> int:
    # Imported here so that other subcommands do not pay for matplotlib.
    from nudge.sessions.plots import FigureFormatError, RunFormatError, draw_run

    try:
        path = draw_run(args.run_dir, args.out)
    except FigureFormatError as error:
        print(f"nudge plot: {error}", file=sys.stderr)
        return 2
    except FileNotFoundError as error:
        print(f"nudge plot: {error}", file=sys.stderr)
        return 2
    except RunFormatError as error:
        print(f"nudge plot: {error}", file=sys.stderr)
        return 1
    except UnicodeDecodeError as error:
        print(f"nudge plot: a run file is not UTF-8 text: {error.reason}", file=sys.stderr)
        return 1
    except OSError as error:
        print(f"nudge plot: {error.filename or args.out}: {error.strerror or error}",
              file=sys.stderr)
        return 2
    print(path)
    return 0
