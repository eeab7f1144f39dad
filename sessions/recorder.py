"""Recording a run: `events.jsonl` (what happened) and `trace.csv` (time series).

Both are written so that the same script and seed give the same bytes: events are plain
JSON with sorted keys after `t` and `kind`, floats already rounded by their writers, and
the trace uses a fixed column order and number format (every number a float, in the
shortest digits that read back exactly).

Neither file ever holds a NaN or an infinity (a faulty sensor can read them; JSON has no
such numbers): in an event one is written as null, in the trace as an empty cell.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from nudge.runtime.records import event_record

from .run_output import EVENTS, TRACE, start_run_folder, write_file

# The version of the run-folder format, in the start event: readers can tell a newer run
# from an older one. Bump it when a field changes meaning or goes (docs/scripts.md).
EVENTS_SCHEMA = 1

# The fixed columns; the trajectory's parameters and every agent's confidence follow.
TRACE_COLUMNS = ("t", "x", "z", "x_ref", "z_ref", "fx", "fz", "shape")


def event_line(event: dict) -> str:
    """One line of events.jsonl, the same bytes whether streamed or written at the end."""
    return json.dumps(event, separators=(", ", ": "), allow_nan=False) + "\n"


@dataclass
class EventLog:
    """Every event of the run, kept (they are few) and, given a `sink`, also streamed."""

    events: list[dict] = field(default_factory=list)
    sink: Callable[[str], None] | None = None

    def __call__(self, kind: str, fields: dict) -> None:
        event = event_record(kind, fields)
        self.events.append(event)
        if self.sink is not None:
            self.sink(event_line(event))

    def of_kind(self, kind: str) -> list[dict]:
        return [e for e in self.events if e["kind"] == kind]

    def dumps(self) -> str:
        return "".join(event_line(e) for e in self.events)


class TraceRecorder:
    """Samples the run at a fixed rate; `sample` is a callable giving one row's values.

    Given a `sink`, each row goes out as a line as soon as it is sampled and none is kept:
    a run's memory does not grow with its length. Without one, rows stay in `rows`."""

    def __init__(self, columns: tuple[str, ...], sample: Callable[[float], list | None], *,
                 period: float = 0.01, sink: Callable[[str], None] | None = None):
        self.name = "recorder"
        self.period = period
        self.columns = columns
        self._sample = sample
        self.rows: list[list] = []
        self.sink = sink
        self.count = 0
        if sink is not None:
            sink(",".join(columns) + "\n")

    def tick(self, t: float) -> None:
        row = self._sample(t)
        if row is None:
            return
        self.count += 1
        if self.sink is not None:
            self.sink(_line(row) + "\n")
        else:
            self.rows.append(row)

    def dumps(self) -> str:
        if self.sink is not None:
            raise RuntimeError("a streamed trace keeps no rows: read the run's trace.csv")
        lines = [",".join(self.columns)]
        for row in self.rows:
            lines.append(_line(row))
        return "\n".join(lines) + "\n"


def _line(row: list) -> str:
    """One row of the trace, its cells joined. A finite float, most cells, is its `repr`
    right here (what `_cell` gives it), without a call of `_cell` per cell."""
    isfinite = math.isfinite
    return ",".join([repr(v) if type(v) is float and isfinite(v) else _cell(v) for v in row])


def _cell(value) -> str:
    """One cell, the same for the streamed and the in-memory trace. A number is written as a
    float, `0.0` never `0` (a reader that infers column types sees floats), in the shortest
    digits that read back to the same float (so `t` keeps its 0.01 s steps at any length of
    run): `repr` of a Python float, which is also deterministic."""
    if value is None or isinstance(value, str):
        return value or ""
    if isinstance(value, bool):
        return str(value)
    if isinstance(value, (int, float, np.floating, np.integer)):
        value = float(value)
        return repr(value) if math.isfinite(value) else ""  # no reading: an empty cell
    return str(value)


def write_run(out_dir: Path, events: EventLog, trace: TraceRecorder) -> None:
    """The run's two files, each renamed into place whole; an older figure is removed
    (the caller draws the new one)."""
    start_run_folder(out_dir)
    write_file(out_dir / EVENTS, events.dumps())
    write_file(out_dir / TRACE, trace.dumps())
