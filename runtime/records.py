"""The values agents post on the blackboard: small frozen records, compared by value."""

from __future__ import annotations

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
