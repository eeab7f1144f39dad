"""Where a run is written: checked before anything is simulated, written file by file so
that a reader never sees half a file, and never left mixed with an older run's files.

A run folder holds `events.jsonl`, `trace.csv` and, unless asked not to, `figure.png`.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from .runfolder import EVENTS_FILE as EVENTS
from .runfolder import FIGURE_FILE as FIGURE
from .runfolder import TRACE_FILE as TRACE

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


def _script_of(events: Path) -> str | None:
    """The script named by a run's start event, if the folder holds a readable one."""
    try:
        with events.open(encoding="utf-8") as lines:
            first = json.loads(lines.readline() or "{}")
    except (OSError, ValueError):
        return None
    return first.get("script") if first.get("kind") == "start" else None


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
