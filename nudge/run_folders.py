"""The run folder of `nudge sim` and `nudge live`: checked before a run, streamed while it
runs (by the session), put in place after it; and the signals that end a run cleanly."""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path


def refused(command: str, out: Path | None, script: str, *, force: bool) -> bool:
    """Whether `out` cannot take a run of `script` (said on stderr); checked before anything
    is simulated, so a bad folder costs nothing."""
    if out is None:
        return False
    from nudge.sessions.run_output import OutputError, check_output

    try:
        check_output(out, script=script, force=force)
    except OutputError as error:
        print(f"nudge {command}: {error}", file=sys.stderr)
        return True
    return False


def write(command: str, out: Path, put: Callable[[Path], None], *, plot: bool) -> int:
    """events.jsonl and trace.csv by `put` (a run result's `write`), then (if `plot`)
    figure.png; 1 if only the figure failed."""
    put(out)
    print(f"wrote {out / 'events.jsonl'} and {out / 'trace.csv'}")
    if not plot:
        return 0
    from nudge.sessions.plots import draw_run

    try:
        print(f"wrote {draw_run(out)}")
    except (OSError, ValueError) as error:
        print(f"nudge {command}: the run is recorded, but its figure failed: {error}",
              file=sys.stderr)
        return 1
    return 0


class Signals:
    """While a run goes on, SIGTERM stops it the way Ctrl+C does (the run keeps what it
    simulated, and the command exits 128 + the signal's number)."""

    def __init__(self) -> None:
        self.exit_code = 130  # 128 + SIGINT

    def __enter__(self) -> Signals:
        import signal

        def terminate(number, frame):
            self.exit_code = 128 + number
            raise KeyboardInterrupt

        self._previous = signal.signal(signal.SIGTERM, terminate)
        return self

    def __exit__(self, *exc) -> None:
        import signal

        signal.signal(signal.SIGTERM, self._previous)
