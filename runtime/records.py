"""The values agents post on the blackboard: small frozen records, compared by value."""

from __future__ import annotations

import math
from dataclasses import dataclass, field


@dataclass(frozen=True, slots=True)
class ImpulseRecord:
    """A detected impulse as preprocessing publishes it; features are in SI units."""

    index: int  # 1, 2, ... in order of detection
    t_start: float  # [s]
    t_end: float  # [s]
    point: tuple[float, float]  # [m] path coordinates
    force: tuple[float, float]  # [N] mean force
    magnitude: float  # [N]
    duration: float  # [s]
    features: dict[str, float | str] = field(hash=False)


@dataclass(frozen=True, slots=True)
class RunnerUp:
    """The best contender for the shape, as posted by itself."""

    agent: str
    family: str
    confidence: float


@dataclass(frozen=True, slots=True)
class ParameterChange:
    seq: int  # per requesting agent, increasing
    parameter: str
    delta: float  # [SI unit of the parameter]
    reflex: bool


@dataclass(frozen=True, slots=True)
class ChangeRequests:
    """An agent's recent change requests. Carttraj applies those with a seq it has not seen;
    keeping a short history makes a burst of reflexes between two carttraj ticks lossless."""

    agent: str
    changes: tuple[ParameterChange, ...]

    HISTORY = 32


def event_record(kind: str, fields: dict) -> dict:
    """One logged event as events.jsonl holds it: `t` rounded to the microsecond, `kind`,
    then the fields in sorted order, every NaN or infinity in them turned into None (null in
    JSON), so that the same run gives the same bytes and never a non-JSON token."""
    event = {"t": round(float(fields.pop("t")), 6), "kind": kind}
    event.update(sorted((k, _finite(v)) for k, v in fields.items()))
    return event


def _finite(value):
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return type(value)(_finite(v) for v in value)
    return value
