"""A population of impulse scripts for holding the fast loop to the reference loop.

The fast loop (quiet stretches in blocks, a plant's agents fused into one step) must give the
events and the trace the per-task reference loop gives, on cases it was not written for. So
the scripts are drawn, from a fixed seed, across what a session can hold: every family and
its parameter ranges, lap times, sensor noise (none included), timed and placed nudges of
every profile, bumps too short to be nudges, a hand resting on the tool, pushes hard enough
to stop the arm, sensor faults of every kind, agents added and removed while running, the
trackball, scheduler jitter; and the shipped examples as they are.

`population(backend, count)` gives (name, script, base folder) triples; `compare(a, b)`
lists how two runs differ, floats within a tolerance.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import yaml

from nudge.rules import rules_dir
from nudge.runtime.paths import FamilyCatalog, shipped_catalog
from nudge.sessions.script import Script, load_script, parse_script

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
TOLERANCE = 1e-9
FAULT_KINDS = ("nan", "inf", "stuck", "saturated", "dropout")
PROFILES = ("half_sine", "square", "triangle", "ramp")


def examples() -> list[tuple[str, Script, Path]]:
    found = sorted(EXAMPLES.glob("*.yaml")) + sorted((EXAMPLES / "gestures").glob("*.yaml"))
    return [(path.relative_to(EXAMPLES).as_posix(), load_script(path), path.parent)
            for path in found]


def _point_on(catalog: FamilyCatalog, family: str, params: dict, rng) -> list[float]:
    """A point of the family's drawn path, where a person would push."""
    path = catalog.path(family, catalog.clamp(family, params)[0])
    x, z = path.point_at(float(rng.uniform(0.0, path.length)))
    return [round(float(x), 4), round(float(z), 4)]


def drawn(backend: str, count: int, *, seed: int = 2712, duration: tuple[float, float]
          = (8.0, 30.0)) -> Iterator[tuple[str, Script, Path]]:
    """`count` scripts drawn from `seed` (see the module docstring)."""
    rng = np.random.default_rng(seed)
    catalog = shipped_catalog()
    families = sorted(catalog.names())
    for k in range(count):
        family = families[int(rng.integers(len(families)))]
        params = {name: round(float(rng.uniform(*p.bounds)), 4)
                  for name, p in catalog.parameters.items()}
        params = {n: round(v, 4) for n, v in catalog.clamp(family, params)[0].items()}
        length = round(float(rng.uniform(*duration)), 2)
        data: dict = {
            "description": f"loop population {k}", "start": {"shape": family, **params},
            "period": round(float(rng.uniform(4.0, 12.0)), 3), "duration": length,
            "seed": int(rng.integers(1 << 20)),
            "noise": 0.0 if rng.random() < 0.15 else round(float(rng.uniform(0.05, 1.0)), 3),
            "backend": backend, "impulses": [],
        }
        for _ in range(int(rng.integers(0, 6))):
            kind = rng.random()
            force = [round(float(v), 2) for v in rng.uniform(-20, 20, 2)]
            impulse: dict = {"force": force}
            if kind < 0.55:  # a nudge
                impulse.update(duration=round(float(rng.uniform(0.1, 0.6)), 3),
                               profile=PROFILES[int(rng.integers(len(PROFILES)))])
            elif kind < 0.7:  # a bump: too short for a nudge, often hard
                impulse.update(duration=round(float(rng.uniform(0.01, 0.04)), 3),
                               force=[round(float(v), 2) for v in rng.uniform(-40, 40, 2)],
                               profile="half_sine")
            elif kind < 0.85:  # a hand resting on the tool
                impulse.update(duration=round(float(rng.uniform(1.0, 4.0)), 2),
                               profile="hold",
                               force=[round(float(v), 2) for v in rng.uniform(-8, 8, 2)])
            else:  # hard enough to stop the arm protectively
                impulse.update(duration=round(float(rng.uniform(0.2, 0.5)), 2),
                               force=[round(float(v), 2) for v in rng.uniform(-80, 80, 2)],
                               profile="half_sine")
            if rng.random() < 0.5:
                impulse["at"] = round(float(rng.uniform(0.2, length - 0.5)), 3)
            else:
                impulse["near"] = _point_on(catalog, family, params, rng)
                impulse["after"] = round(float(rng.uniform(0.0, length * 0.7)), 3)
                impulse["within"] = 0.03
            data["impulses"].append(impulse)
        if rng.random() < 0.25:
            data["faults"] = [{
                "at": round(float(rng.uniform(0.5, length - 0.5)), 3),
                "duration": round(float(rng.uniform(0.01, 0.6)), 3),
                "kind": FAULT_KINDS[int(rng.integers(len(FAULT_KINDS)))]}
                for _ in range(int(rng.integers(1, 3)))]
        if rng.random() < 0.2:
            agents = sorted(a.stem for a in rules_dir().glob("*.nudge")
                            if a.stem not in ("features", "families", "parameters"))
            data["directives"] = [
                {"at": round(float(rng.uniform(0.5, length / 2)), 3),
                 "remove": agents[int(rng.integers(len(agents)))]},
                {"at": round(float(rng.uniform(length / 2, length - 0.2)), 3),
                 "add": str(rules_dir() / f"{agents[int(rng.integers(len(agents)))]}.nudge")}]
        if rng.random() < 0.1:
            data["input"] = "trackball"
            data.pop("faults", None) if rng.random() < 0.5 else None
        if rng.random() < 0.1:
            data["jitter"] = round(float(rng.uniform(0.01, 0.2)), 3)
        name = f"drawn-{backend}-{k}"
        yield name, parse_script(yaml.safe_dump(data, sort_keys=False), name=name), ROOT


def population(backend: str, count: int, *, seed: int = 2712,
               duration: tuple[float, float] = (8.0, 30.0)
               ) -> list[tuple[str, Script, Path]]:
    """The shipped examples (every one on the kinematic plant; the top-level ones on MuJoCo,
    whose gesture performances are long) and `count` drawn scripts."""
    shipped = examples()
    if backend == "mujoco":
        shipped = [case for case in shipped if "/" not in case[0]]
    return shipped + list(drawn(backend, count, seed=seed, duration=duration))


# ---- comparing two runs -------------------------------------------------------------------

def _close(a, b, tolerance: float) -> bool:
    if isinstance(a, float) or isinstance(b, float):
        if a is None or b is None or isinstance(a, (str, bool)) or isinstance(b, (str, bool)):
            return a == b
        return (math.isnan(a) and math.isnan(b)) or math.isclose(a, b, rel_tol=0.0,
                                                                  abs_tol=tolerance)
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_close(a[k], b[k], tolerance) for k in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_close(x, y, tolerance) for x, y in zip(a, b, strict=False))
    return a == b


def compare_events(a: list[dict], b: list[dict], tolerance: float = TOLERANCE) -> list[str]:
    """Where two event logs differ: every field, floats within `tolerance`."""
    problems = []
    for i, (x, y) in enumerate(zip(a, b, strict=False)):
        if not _close(x, y, tolerance):
            problems.append(f"event {i}: {x}\n      vs {y}")
            if len(problems) >= 5:
                break
    if len(a) != len(b):
        problems.append(f"{len(a)} events against {len(b)}")
    return problems


def _cell(text: str):
    if text == "":
        return None
    try:
        return float(text)
    except ValueError:
        return text


def compare_traces(a: str, b: str, tolerance: float = TOLERANCE) -> list[str]:
    """Where two trace.csv texts differ: headers exactly, every number within `tolerance`."""
    rows_a = list(csv.reader(io.StringIO(a)))
    rows_b = list(csv.reader(io.StringIO(b)))
    problems = []
    if rows_a[:1] != rows_b[:1]:
        return [f"headers differ: {rows_a[:1]} vs {rows_b[:1]}"]
    header = rows_a[0]
    for i, (x, y) in enumerate(zip(rows_a[1:], rows_b[1:], strict=False), start=2):
        cells = [(h, p, q) for h, p, q in zip(header, map(_cell, x), map(_cell, y), strict=False)
                 if not _close(p, q, tolerance)]
        if cells or len(x) != len(y):
            problems.append(f"trace line {i}: " + ", ".join(f"{h} {p!r} vs {q!r}"
                                                           for h, p, q in cells[:4]))
            if len(problems) >= 5:
                break
    if len(rows_a) != len(rows_b):
        problems.append(f"{len(rows_a)} trace lines against {len(rows_b)}")
    return problems
