"""The `nudge` command: one subcommand per job, each in its own module.

Exit codes are the contract for scripts and CI: 0 clean, 1 the input has errors (or warnings
with --strict), 2 usage or I/O problems. Anything else (3) is a bug in nudge: it is reported
in one line, and the traceback is shown only with NUDGE_DEBUG=1.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence

# The arm's linear algebra is on 6x6 matrices, a thousand times a second: BLAS threads only
# cost there (on a shared 2-core machine OpenBLAS makes a 6x6 solve 30x slower). Set for the
# command before numpy is first imported; a value the user has set is kept. (An embedding
# sets these in its own process: docs/engine.md.)
for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

from . import (  # noqa: E402 - after the BLAS settings above, before numpy
    __version__,
    bench_cmd,
    check_cmd,
    examples_cmd,
    explain_cmd,
    export_cmd,
    live_cmd,
    lsp_cmd,
    plot_cmd,
    plot_sets_cmd,
    replay_cmd,
    sim_cmd,
    tune_cmd,
)

INTERNAL_ERROR = 3

# Each module imports its heavy layers (MuJoCo, matplotlib) inside `run`, so `nudge check`
# never pays for them.
_COMMANDS = {"check": check_cmd, "sim": sim_cmd, "explain": explain_cmd, "plot": plot_cmd,
             "live": live_cmd, "replay": replay_cmd, "bench": bench_cmd, "tune": tune_cmd,
             "export": export_cmd, "examples": examples_cmd, "lsp": lsp_cmd,
             "plot-sets": plot_sets_cmd}


def build_parser(only: str | None = None) -> tuple[argparse.ArgumentParser, dict]:
    """Every command is listed; `only`: just that one is given its options (the one on the
    command line: building all twelve is a sixtieth of a short run's start-up)."""
    parser = argparse.ArgumentParser(
        prog="nudge", description="Nudge a robot's repeating trajectory into a new one.")
    parser.add_argument("--version", action="version", version=f"nudge {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, module in _COMMANDS.items():
        command = sub.add_parser(name, help=module.HELP, description=module.HELP)
        if only is None or name == only:
            module.add_arguments(command)
    return parser, _COMMANDS


def main(argv: Sequence[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser, commands = build_parser(argv[0] if argv and argv[0] in _COMMANDS else None)
    try:
        args = parser.parse_args(argv)
    except SystemExit as exit_:
        return int(exit_.code or 0)
    if args.command is None:
        parser.print_help(sys.stderr)
        return 2
    try:
        return commands[args.command].run(args)
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # `nudge explain run | head`: the reader left; so do we
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except Exception as error:  # noqa: BLE001 - the last line of defence against tracebacks
        if os.environ.get("NUDGE_DEBUG"):
            import traceback

            traceback.print_exc()
        print(f"nudge: internal error: {type(error).__name__}: {error} "
              f"(set NUDGE_DEBUG=1 for the traceback)", file=sys.stderr)
        return INTERNAL_ERROR


if __name__ == "__main__":
    sys.exit(main())
