"""Where a run is written: checked before anything is simulated, streamed while it runs,
moved into place whole at its end, and never left mixed with an older run's files.

A run folder holds `events.jsonl`, `trace.csv` and, unless asked not to, `figure.png`.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path
from typing import TextIO

from .run_files import EVENTS_FILE as EVENTS
from .run_files import FIGURE_FILE as FIGURE
from .run_files import TRACE_FILE as TRACE

RUN_FILES = (EVENTS, TRACE, FIGURE)


class OutputError(ValueError):
    """An output folder that cannot take the run; the message says why and what to do."""


def check_output(out: Path, *, script: str, force: bool = False) -> None:
    """Refuse `out` now, not after the simulation: a file in its place or above it, a place
    this user cannot write, a folder of other files, or another script's run (unless
    `force`). A previous run of the same script is replaced."""
    if out.exists() and not out.is_dir():
        raise OutputError(f"{out}: is a file, not a folder for the run")
    parent = out
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise OutputError(f"{out}: {parent} is a file, so no folder can be made under it")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputError(f"{out}: cannot write in {parent} (permission denied)")
    if not out.is_dir() or force:
        return
    others = sorted(p.name for p in out.iterdir() if p.name not in RUN_FILES)
    if others:
        raise OutputError(f"{out}: holds files that are not a run's ({', '.join(others[:5])}"
                          f"{', ...' if len(others) > 5 else ''}); choose another folder, or "
                          "--force to write the run beside them")
    previous = _script_of(out / EVENTS)
    if previous is not None and not _same_script(previous, script):
        raise OutputError(f"{out}: holds a run of {previous}, not of {script}; choose "
                          "another folder, or --force to replace it")


def _same_script(a: str, b: str) -> bool:
    """Two names of one script: the same file when both are files here, else the same name
    (a run made from another folder names its script relative to that folder)."""
    pa, pb = Path(a), Path(b)
    if pa.is_file() and pb.is_file():
        return pa.resolve() == pb.resolve()
    return pa.name == pb.name


def start_event(events: Path) -> dict | None:
    """A run's start event (the first line of its events.jsonl), if readable."""
    try:
        with events.open(encoding="utf-8") as lines:
            first = json.loads(lines.readline() or "{}")
    except (OSError, ValueError):
        return None
    return first if isinstance(first, dict) and first.get("kind") == "start" else None


def _script_of(events: Path) -> str | None:
    """The script named by a run's start event, if the folder holds a readable one."""
    start = start_event(events)
    return None if start is None else start.get("script")


def write_file(path: Path, text: str) -> None:
    """Write beside, then rename into place: the file is either the old one or the new."""
    temporary = path.with_name(f".{path.name}.partial")
    temporary.write_text(text, encoding="utf-8")
    os.replace(temporary, path)


def start_run_folder(out: Path) -> None:
    """Make the folder, and take away an older run's figure: a run written with --no-plot
    must not sit beside a figure of another run."""
    out.mkdir(parents=True, exist_ok=True)
    (out / FIGURE).unlink(missing_ok=True)


class RunStream:
    """A run's two files, written line by line as it goes into a hidden folder beside `out`
    (`.NAME.partial-PID`), and moved into `out` by `commit`. Memory stays flat however long
    the run; a reader of `out` sees the previous run or this one; and a process killed
    outright (SIGKILL, power) leaves what it streamed in the partial folder, whole lines
    only up to the last second of simulated time."""

    TRACE_FLUSH = 100  # rows: one simulated second at 100 Hz

    def __init__(self, out: Path) -> None:
        self.out = out
        self.partial = out.parent / f".{out.name}.partial-{os.getpid()}"
        if self.partial.exists():
            shutil.rmtree(self.partial)
        self.partial.mkdir(parents=True)
        self._events: TextIO = (self.partial / EVENTS).open("w", encoding="utf-8", newline="")
        self._trace: TextIO = (self.partial / TRACE).open("w", encoding="utf-8", newline="")
        self._rows = 0

    def event(self, line: str) -> None:
        self._events.write(line)
        self._events.flush()  # events are rare and each one matters

    def trace(self, line: str) -> None:
        self._trace.write(line)
        self._rows += 1
        if self._rows % self.TRACE_FLUSH == 0:
            self._trace.flush()

    def close(self) -> None:
        self._events.close()
        self._trace.close()

    def discard(self) -> None:
        """A run that never started: nothing of it is kept."""
        self.close()
        shutil.rmtree(self.partial, ignore_errors=True)

    def commit(self) -> None:
        """Put the finished files in `out`: the folder renamed into place when `out` is new,
        else each file replaced (so that files beside a run, kept with --force, stay), and
        an older run's figure taken away."""
        self.close()
        if not self.out.exists():
            os.replace(self.partial, self.out)
            return
        for name in (EVENTS, TRACE):
            os.replace(self.partial / name, self.out / name)
        (self.out / FIGURE).unlink(missing_ok=True)
        self.partial.rmdir()
