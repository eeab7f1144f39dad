"""The run folder of `nudge sim` and `nudge live`: checked before a run, written after it."""

from __future__ import annotations

import sys
from pathlib import Path


def refused(command: str, out: Path | None, script: str, *, force: bool) -> bool:
    """Whether `out` cannot take a run of `script` (said on stderr); checked before anything
    is simulated, so a bad folder costs nothing."""
    if out is None:
        return False
    from nudge.sim.run_output import OutputError, check_output

    try:
        check_output(out, script=script, force=force)
    except OutputError as error:
        print(f"nudge {command}: {error}", file=sys.stderr)
        return True
    return False


def write(command: str, out: Path, events, trace, *, plot: bool) -> int:
    """events.jsonl, trace.csv and (if `plot`) figure.png; 1 if only the figure failed."""
    from nudge.sim.recorder import write_run

    write_run(out, events, trace)
    print(f"wrote {out / 'events.jsonl'} and {out / 'trace.csv'}")
    if not plot:
        return 0
    from nudge.sim.plots import draw_run

    try:
        print(f"wrote {draw_run(out)}")
    except (OSError, ValueError) as error:
        print(f"nudge {command}: the run is recorded, but its figure failed: {error}",
              file=sys.stderr)
        return 1
    return 0
