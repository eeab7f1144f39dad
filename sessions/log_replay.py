"""Replaying a recorded force/torque log through the network: `nudge replay LOG`.

A log is a CSV file, one row per sample, with a header naming its columns:

- `t` [s], increasing;
- the external force on the tool [N]: `fx, fy, fz` in the robot's world frame, or `fx, fz`
  in the path plane (x to the operator's right, z up); an empty cell is no reading;
- the tool tip's position [m]: `px, py, pz` (world) or `x, z` (path plane);
- optionally its velocity [m/s]: `vx, vy, vz` (world) or `vx, vz` (plane); without it the
  velocity is the position's central difference.

Other columns are ignored, so the `trace.csv` of a `nudge sim` run is a log (path plane). The
samples are interpolated linearly to the network's 1 kHz, and the run is the same as a
`nudge sim` run: the same run folder, events and figure, with the log as the "plant".
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from nudge.runtime import keys
from nudge.runtime.blackboard import Blackboard
from nudge.runtime.plane import DEFAULT_FRAME, PlaneFrame
from nudge.runtime.reference import reference_at
from nudge.runtime.sensor_health import SensorSpec
from nudge.sim.sensor_faults import WRIST_RANGE

from .run_output import EVENTS, start_event

PERIOD = 0.001  # [s] the rate the log is replayed at


class LogError(ValueError):
    """A log that cannot be replayed; the message names the file, the line and the column."""


@dataclass(frozen=True)
class ForceLog:
    """A log in path coordinates: times (n,), positions, velocities and forces (n, 2); a
    force row of NaN is no reading."""

    source: str
    t: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    force: np.ndarray

    @property
    def duration(self) -> float:
        return float(self.t[-1])


def _columns(path: Path) -> tuple[list[str], list[tuple[int, list[str]]]]:
    """The header and the data rows with their line numbers (blank lines skipped)."""
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as error:
        raise LogError(f"{path}: not UTF-8 text ({error.reason} at byte {error.start})") \
            from None
    reader = csv.reader(io.StringIO(text, newline=""))
    rows = [(reader.line_num, row) for row in reader]
    if not rows:
        raise LogError(f"{path}: empty (expected a header row naming the columns)")
    header = [name.strip() for name in rows[0][1]]
    return header, [(number, row) for number, row in rows[1:] if row]


def read_log(path: Path | str, *, frame: PlaneFrame = DEFAULT_FRAME) -> ForceLog:
    """The log at `path`, checked: a missing column, a cell that is not a number, a time
    that is not finite or goes back are errors naming the line and the column."""
    path = Path(path)
    if path.is_dir():
        raise LogError(f"{path}: is a folder; give the log file (a run's trace.csv, say)")
    header, rows = _columns(path)
    world_position = {"px", "py", "pz"} <= set(header)
    if not world_position and not {"x", "z"} <= set(header):
        raise LogError(f"{path}:1: the header needs t, the position (px, py, pz or x, z) and "
                       f"the force (fx, fy, fz or fx, fz); it has: {', '.join(header)}")
    world_force = "fy" in header
    wanted = ["t", *(("px", "py", "pz") if world_position else ("x", "z")),
              *(("fx", "fy", "fz") if world_force else ("fx", "fz"))]
    velocity = [c for c in (("vx", "vy", "vz") if world_position else ("vx", "vz"))
                if c in header]
    missing = [c for c in wanted if c not in header]
    if missing:
        raise LogError(f"{path}:1: no column {', '.join(missing)}; it has: {', '.join(header)}")
    use = wanted + (velocity if len(velocity) == (3 if world_position else 2) else [])
    index = {name: header.index(name) for name in use}
    values = {name: [] for name in use}
    for number, row in rows:
        if len(row) != len(header):
            raise LogError(f"{path}:{number}: {len(row)} cells, the header has {len(header)}")
        for name in use:
            cell = row[index[name]].strip()
            if cell == "" and name.startswith("f"):
                values[name].append(math.nan)  # no reading
                continue
            try:
                value = float(cell)
            except ValueError:
                raise LogError(f"{path}:{number}: column {name!r}: {cell!r} is not a number") \
                    from None
            if not math.isfinite(value) and not name.startswith("f"):
                raise LogError(f"{path}:{number}: column {name!r}: {cell} is not finite")
            values[name].append(value)
    t = np.array(values["t"])
    if t.size < 2:
        raise LogError(f"{path}: needs at least two samples, has {t.size}")
    back = np.flatnonzero(np.diff(t) <= 0)
    if back.size:
        raise LogError(f"{path}:{rows[int(back[0]) + 1][0]}: t does not increase "
                       f"({t[back[0]]:g} then {t[back[0] + 1]:g})")
    if t[0] < 0:
        raise LogError(f"{path}:{rows[0][0]}: t starts before 0 ({t[0]:g} s)")

    def plane(names: tuple[str, ...], point: bool) -> np.ndarray:
        if len(names) == 2:
            return np.column_stack([values[n] for n in names])
        convert = frame.point_to_plane if point else frame.vector_to_plane
        return np.array([convert(v) for v in zip(*(values[n] for n in names), strict=True)])

    position = plane(("px", "py", "pz") if world_position else ("x", "z"), True)
    force = plane(("fx", "fy", "fz") if world_force else ("fx", "fz"), False)
    force[~np.all(np.isfinite(force), axis=1)] = np.nan  # a part missing: no reading
    if len(use) > len(wanted):
        speed = plane(tuple(velocity), False)
    else:
        speed = np.gradient(position, t, axis=0)
    return ForceLog(str(path), t, position, speed, force)


def run_start(log_path: Path) -> dict | None:
    """The `start` event of the run a trace belongs to (events.jsonl beside it), if any."""
    return start_event(log_path.parent / EVENTS)


class LogPlant:
    """The log as the network's plant: at each millisecond the samples around it,
    interpolated, published as the wrist sensor and the tool's state would be."""

    name = "plant"

    def __init__(self, board: Blackboard, log: ForceLog) -> None:
        self.log = log
        self.period = PERIOD
        self.client = board.client(self.name, reads=[keys.REFERENCE],
                                   writes=[keys.EE_POSITION, keys.EE_VELOCITY, keys.WRENCH])
        steps = np.diff(log.t)
        self.sensor_spec = SensorSpec(range=WRIST_RANGE, period=max(PERIOD, float(
            np.median(steps))), noise=0.0)
        self.position = tuple(log.position[0])
        self.velocity = tuple(log.velocity[0])
        self.applied = (0.0, 0.0)
        self.reference = (math.nan, math.nan)
        self._k = 0

    def tick(self, t: float) -> None:
        log, k = self.log, self._k
        while k + 2 < len(log.t) and log.t[k + 1] <= t:
            k += 1
        self._k = k
        t0, t1 = log.t[k], log.t[k + 1]
        u = min(max((t - t0) / (t1 - t0), 0.0), 1.0)

        def between(a: np.ndarray) -> list[float]:
            return (a[k] + u * (a[k + 1] - a[k])).tolist()

        self.position, self.velocity = tuple(between(log.position)), tuple(between(log.velocity))
        self.client.set(keys.EE_POSITION, self.position)
        self.client.set(keys.EE_VELOCITY, self.velocity)
        near = log.force[k] if u < 0.5 else log.force[k + 1]
        if np.all(np.isfinite(near)):  # no reading where the log has none
            force = tuple(between(log.force)) if np.all(np.isfinite(log.force[k:k + 2])) \
                else tuple(near.tolist())
            self.applied = force
            self.client.set(keys.WRENCH, force)
        entry = self.client.entry(keys.REFERENCE)
        if entry is not None:
            self.reference = reference_at(entry, t)[0]
