"""A run folder (`events.jsonl`, `trace.csv`) read, checked and turned into a `Run`.

Reading is separate from drawing so that a run can be inspected, tested or redrawn without
matplotlib, and so that every malformed line is reported as `path:line: message` before any
figure is attempted. Nothing here knows a shape, agent or parameter name: the run's start
event says which families exist, what kind each agent is and each parameter's unit.
"""

from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .run_files import EVENTS_FILE, FIGURE_FILE, TRACE_FILE

__all__ = [
    "AGENT_KINDS", "CONFIDENCE_PREFIX", "EVENTS_FILE", "FIGURE_FILE", "TRACE_FILE", "Impulse",
    "ParamChange",
    "Phase", "Run", "RunFormatError", "lap_window", "load_run", "read_events", "read_trace",
]


REQUIRED_COLUMNS = ("t", "x", "z", "x_ref", "z_ref", "fx", "fz")
TEXT_COLUMNS = frozenset({"shape"})  # every other named column of the spec is numeric
NUMERIC_COLUMNS = frozenset(REQUIRED_COLUMNS)
CONFIDENCE_PREFIX = "confidence."
# No shape, agent or parameter name is known here: the start event says which families exist
# (`families`), what kind each agent is (`agent_kinds`) and each parameter's unit
# (`parameter_units`); without them the figure falls back on what the data shows.
AGENT_KINDS = ("shape", "parameter", "signed", "sensor")


class RunFormatError(ValueError):
    """A run file that is not in the run-folder format; `line` is 1-based, or None."""

    def __init__(self, path: Path | str, line: int | None, message: str) -> None:
        self.path, self.line, self.message = Path(path), line, message
        where = f"{self.path}:{line}" if line is not None else f"{self.path}"
        super().__init__(f"{where}: {message}")


# ---- reading ----------------------------------------------------------------------------------

_EVENT_FIELDS = {  # kind -> fields the figure needs; other kinds are skipped unchecked
    "start": ("shape",),
    "impulse": ("index", "point", "force"),
    "shape": ("to",),
    "param": ("name", "from", "to"),
    "end": (),
}


def _read_text(path: Path) -> str:
    """The file as text; a file that is not UTF-8 is malformed, at the line of the bad byte."""
    data = path.read_bytes()
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as error:
        line = data.count(b"\n", 0, error.start) + 1
        raise RunFormatError(path, line, "not UTF-8 text") from None


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _is_pair(value: Any) -> bool:
    return isinstance(value, list | tuple) and len(value) == 2 and all(map(_is_number, value))


def read_events(path: Path | str) -> list[dict[str, Any]]:
    """The events of `events.jsonl`, in file order; blank lines are skipped.

    Every line must be a JSON object with a number `t` [s] and a string `kind`; the kinds the
    figure draws (start, impulse, shape, param, end) must have their fields. Raises
    `RunFormatError` naming the file and line, `FileNotFoundError` if the file is missing.
    """
    path = Path(path)
    events = []
    for number, text in enumerate(_read_text(path).split("\n"), start=1):
        if not text.strip():
            continue
        try:
            event = json.loads(text)
        except json.JSONDecodeError as error:
            raise RunFormatError(path, number, f"not valid JSON: {error.msg}") from None
        if not isinstance(event, dict):
            raise RunFormatError(path, number, "expected a JSON object {...}")
        if not _is_number(event.get("t")):
            raise RunFormatError(path, number, "'t' must be a number of seconds")
        if not isinstance(event.get("kind"), str):
            raise RunFormatError(path, number, "'kind' must be a string")
        missing = [f for f in _EVENT_FIELDS.get(event["kind"], ()) if f not in event]
        if missing:
            raise RunFormatError(path, number, f"{event['kind']} event lacks "
                                 + ", ".join(repr(f) for f in missing))
        if event["kind"] == "impulse" and not (_is_pair(event["point"])
                                               and _is_pair(event["force"])):
            raise RunFormatError(path, number, "impulse 'point' and 'force' must be "
                                 "[x, z] pairs of numbers")
        if event["kind"] == "impulse" and not (isinstance(event["index"], int)
                                               and _is_number(event.get("t_start", 0.0))):
            raise RunFormatError(path, number, "impulse 'index' must be an integer and "
                                 "'t_start' a number of seconds")
        if event["kind"] == "param" and not (_is_number(event["from"])
                                             and _is_number(event["to"])):
            raise RunFormatError(path, number, "param 'from' and 'to' must be numbers")
        events.append(event)
    if not events:
        raise RunFormatError(path, None, "no events (expected a start line)")
    return events


def _numeric(name: str) -> bool:
    return name in NUMERIC_COLUMNS or name.startswith(CONFIDENCE_PREFIX)


def read_trace(path: Path | str) -> dict[str, np.ndarray]:
    """The columns of `trace.csv` by name, in file order.

    Columns of the spec (t, x, z, x_ref, z_ref, fx, fz, the parameters, confidence.*) are
    float arrays, empty cells NaN; the writer puts every number as a float in shortest
    round-trip digits (`0.0`, `0.30000000000000004`), so the arrays are the values that
    were recorded, bit for bit (older runs, with 6 significant digits, read the same way);
    `shape` is an array of str; any other column is float if all its cells are numbers,
    else str. t must not decrease. Raises
    `RunFormatError` naming the file and line, `FileNotFoundError` if the file is missing.
    """
    path = Path(path)
    rows = list(csv.reader(io.StringIO(_read_text(path), newline="")))
    if not rows:
        raise RunFormatError(path, None, "empty file (expected a header row)")
    header = [name.strip() for name in rows[0]]
    missing = [name for name in REQUIRED_COLUMNS if name not in header]
    if missing:
        raise RunFormatError(path, 1, "header lacks column " + ", ".join(missing)
                             + f" (has: {', '.join(header)})")
    body = [(number, row) for number, row in enumerate(rows[1:], start=2) if row]
    if not body:
        raise RunFormatError(path, None, "no data rows after the header")
    for number, row in body:
        if len(row) != len(header):
            raise RunFormatError(path, number, f"{len(row)} cells, the header has "
                                 f"{len(header)}")
    columns: dict[str, np.ndarray] = {}
    for j, name in enumerate(header):
        cells = [row[j].strip() for _, row in body]
        if name in TEXT_COLUMNS:
            columns[name] = np.array(cells, dtype=str)
            continue
        try:
            columns[name] = np.array([c if c else "nan" for c in cells], dtype=float)
        except ValueError:
            if not _numeric(name):
                columns[name] = np.array(cells, dtype=str)
                continue
            for number, cell in zip((n for n, _ in body), cells, strict=True):
                try:
                    float(cell or "nan")
                except ValueError:
                    raise RunFormatError(path, number, f"column {name!r}: {cell!r} is not "
                                         "a number") from None
    t = columns["t"]
    if not np.all(np.isfinite(t)):
        bad = int(np.flatnonzero(~np.isfinite(t))[0])
        raise RunFormatError(path, body[bad][0], "t is empty or not finite")
    back = np.flatnonzero(np.diff(t) < 0)
    if back.size:
        raise RunFormatError(path, body[int(back[0]) + 1][0], "t goes backwards")
    return columns


# ---- the run ----------------------------------------------------------------------------------

@dataclass(frozen=True)
class Impulse:
    """One detected force impulse: `t` is its end [s], point [m], force the mean [N]."""

    index: int
    t: float
    t_start: float
    point: tuple[float, float]
    force: tuple[float, float]
    script_label: str | None = None  # the `label:` of the script impulse that caused it
    script_impulse: int | None = None  # that impulse's place in the script, from 1

    @property
    def label(self) -> str:
        """The script's name for it (so the figure's f1 is the script's f1), else its place
        in the script, else in detection order (a run of no script, or an older run)."""
        if self.script_label:
            return self.script_label
        return f"f{self.script_impulse if self.script_impulse else self.index}"


@dataclass(frozen=True)
class ParamChange:
    """A parameter change: `reflex` when a reflex made it, not a vote."""

    t: float
    name: str
    before: float
    after: float
    agent: str = ""
    reflex: bool = False

    unit: str | None = None  # the unit the rule files declare it in, e.g. "cm"

    @property
    def label(self) -> str:
        delta = self.after - self.before
        if self.unit:
            scale = _UNIT_SCALES.get(self.unit, 1.0)
            return f"{self.name} {delta / scale:+.3g} {self.unit}"
        return f"{self.name} {delta:+.3g}"


_UNIT_SCALES = {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "deg": math.pi / 180, "rad": 1.0}


@dataclass(frozen=True)
class Phase:
    """A stretch of the run on one shape: [t0, t1) in seconds; `number` counts from 1."""

    number: int
    shape: str
    t0: float
    t1: float


@dataclass(frozen=True)
class Run:
    """A run folder, read and checked."""

    folder: Path
    events: list[dict[str, Any]]
    trace: dict[str, np.ndarray]
    phases: tuple[Phase, ...]
    impulses: tuple[Impulse, ...]
    param_changes: tuple[ParamChange, ...]
    period: float | None  # [s] lap time from the start event, if given
    start: dict[str, Any] = field(default_factory=dict)

    @property
    def agents(self) -> list[str]:
        """Agent names with a confidence column, in column order."""
        return [n[len(CONFIDENCE_PREFIX):] for n in self.trace if n.startswith(CONFIDENCE_PREFIX)]

    def phase_of(self, t: float) -> Phase:
        """The phase at time t [s]."""
        for phase in self.phases:
            if t < phase.t1:
                return phase
        return self.phases[-1]

    def phase_of_impulse(self, impulse: Impulse) -> Phase:
        """The phase an impulse was applied in: the one at its middle, so that an impulse
        that ends with the shape change it caused belongs to the shape it changed."""
        return self.phase_of((impulse.t_start + impulse.t) / 2)


def load_run(folder: Path | str) -> Run:
    """Read and check a run folder. Raises FileNotFoundError or RunFormatError."""
    folder = Path(folder)
    if not folder.is_dir():
        raise FileNotFoundError(f"{folder}: no such run folder")
    for name in (EVENTS_FILE, TRACE_FILE):
        if not (folder / name).is_file():
            raise FileNotFoundError(f"{folder / name}: missing (a run folder holds "
                                    f"{EVENTS_FILE} and {TRACE_FILE})")
    events = read_events(folder / EVENTS_FILE)
    trace = read_trace(folder / TRACE_FILE)
    t = trace["t"]
    start = next((e for e in events if e["kind"] == "start"), {})
    end = next((e for e in reversed(events) if e["kind"] == "end"), None)
    first = start.get("shape") or (str(trace["shape"][0]) if "shape" in trace else "?")
    t_end = float(t[-1]) if end is None else max(float(end["t"]), float(t[-1]))
    bounds: list[tuple[float, str]] = [(float(t[0]), str(first))]
    changes = sorted((e for e in events if e["kind"] == "shape"), key=lambda e: e["t"])
    for event in changes:  # a change at or before the first sample just renames the start
        if float(event["t"]) <= bounds[-1][0]:
            bounds[-1] = (bounds[-1][0], str(event["to"]))
        else:
            bounds.append((float(event["t"]), str(event["to"])))
    phases = tuple(Phase(i + 1, shape, t0, bounds[i + 1][0] if i + 1 < len(bounds) else t_end)
                   for i, (t0, shape) in enumerate(bounds))
    impulses = tuple(
        Impulse(int(e["index"]), float(e["t"]), float(e.get("t_start", e["t"])),
                (float(e["point"][0]), float(e["point"][1])),
                (float(e["force"][0]), float(e["force"][1])),
                e["label"] if isinstance(e.get("label"), str) else None,
                e["script_impulse"] if isinstance(e.get("script_impulse"), int) else None)
        for e in events if e["kind"] == "impulse")
    units = start.get("parameter_units") or {}
    params = tuple(
        ParamChange(float(e["t"]), str(e["name"]), float(e["from"]), float(e["to"]),
                    str(e.get("agent", "")), bool(e.get("reflex", False)),
                    units.get(str(e["name"])))
        for e in events if e["kind"] == "param")
    period = start.get("period")
    return Run(folder, events, trace, phases, impulses, params,
               float(period) if _is_number(period) and period > 0 else None, start)


def lap_window(t: np.ndarray, ref: np.ndarray, phase: Phase,
               period: float | None) -> tuple[int, int]:
    """Index range [i0, i1) of one lap of `phase`: the lap that ends with the phase.

    The end is the last sample before the phase ends; the start is the sample about one
    period earlier (0.75 to 1.25 periods) where the reference (N, 2) comes back closest to its
    end position and velocity, so a lap stretched by a parameter change is still whole. With
    no period, or a phase shorter than 0.75 periods, the whole phase is the lap.
    """
    before_end = (t < phase.t1) if phase.t1 < t[-1] else (t <= phase.t1)  # the last phase
    inside = np.flatnonzero((t >= phase.t0) & before_end)  # keeps the last sample
    if inside.size == 0:  # a phase between two samples: the nearest sample
        i = int(np.clip(np.searchsorted(t, phase.t0), 0, len(t) - 1))
        return i, i + 1
    i_first, i_last = int(inside[0]), int(inside[-1])
    if period is None or t[i_last] - t[i_first] < 0.75 * period:
        return i_first, i_last + 1
    candidates = np.flatnonzero((t >= max(t[i_last] - 1.25 * period, t[i_first]))
                                & (t <= t[i_last] - 0.75 * period))
    if candidates.size == 0:
        return i_first, i_last + 1
    ref = ref[i_first:i_last + 1]  # the phase alone: no velocity across its ends
    velocity = np.gradient(ref, t[i_first:i_last + 1], axis=0)
    extent = max(float(np.ptp(ref, axis=0).max()), 1e-6)
    speed = max(float(np.linalg.norm(velocity, axis=1).max()), 1e-6)
    local = candidates - i_first
    score = (np.linalg.norm(ref[local] - ref[-1], axis=1) / extent
             + np.linalg.norm(velocity[local] - velocity[-1], axis=1) / speed)
    return int(candidates[int(np.argmin(score))]), i_last + 1
