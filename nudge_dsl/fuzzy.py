"""Fuzzy sets: membership shapes, hedges and the T-norm/S-norm pairs.

Every numeric shape is a trapezoid in disguise (a triangle has one flat top point, a shoulder
an infinite side, a crisp interval vertical sides), except the gaussian. Keeping one canonical
form means one formula to get right, to vectorise and to emit as code in `compiler`.
Circular features (angles) wrap the input into the period centred on the set before applying
the shape, so `against = triangle(135 deg, 180 deg, 225 deg)` works across the +-180 seam.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

INF = math.inf

# name -> (number of parameters, how the parameters are ordered, a reading for the docs)
SHAPES: dict[str, tuple[int, str]] = {
    "triangle": (3, "a <= b <= c with a < c: 0 at a, 1 at b, 0 at c"),
    "trapezoid": (4, "a <= b <= c <= d with a < d: rises a..b, 1 on b..c, falls c..d"),
    "left_shoulder": (2, "a < b: 1 up to a, falls to 0 at b"),
    "right_shoulder": (2, "a < b: 0 up to a, rises to 1 at b"),
    "gaussian": (2, "mean, sigma with sigma > 0"),
    "interval": (2, "a <= b: crisp, 1 on [a, b] and 0 elsewhere"),
}

HEDGES: dict[str, float] = {"very": 2.0, "somewhat": 0.5}  # exponents (Zadeh)

LOGICS: dict[str, str] = {
    "min_max": "and = minimum, or = maximum (Zadeh)",
    "product": "and = product, or = probabilistic sum a + b - ab",
}


@dataclass(frozen=True, slots=True)
class Membership:
    """A checked set in SI units: `shape` is 'trapezoid' or 'gaussian' after `canonical`."""

    shape: str
    params: tuple[float, ...]
    period: float | None = None  # the domain's width when the feature is circular

    @property
    def centre(self) -> float:
        if self.shape == "gaussian":
            return self.params[0]
        a, b, c, d = self.params
        if math.isinf(a) or math.isinf(d):
            return b if math.isinf(d) else c
        return (b + c) / 2.0

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """Where the membership changes slope: used by the linter to sample the domain."""
        if self.shape == "gaussian":
            mean, sigma = self.params
            return (mean - 3 * sigma, mean, mean + 3 * sigma)
        return tuple(p for p in self.params if not math.isinf(p))

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """Reference evaluation (numpy); the compiler emits the same formula inline."""
        x = np.asarray(x, dtype=float)
        if self.period is not None:
            x = wrap(x, self.centre, self.period)
        if self.shape == "gaussian":
            mean, sigma = self.params
            return np.exp(-0.5 * ((x - mean) / sigma) ** 2)
        a, b, c, d = self.params
        rising = _edge(x, a, b, rising=True)
        falling = _edge(x, c, d, rising=False)
        return np.clip(np.minimum(rising, falling), 0.0, 1.0)


def canonical(shape: str, params: tuple[float, ...], period: float | None = None) -> Membership:
    """Rewrite any shape as the trapezoid (or gaussian) it stands for."""
    if shape == "triangle":
        a, b, c = params
        return Membership("trapezoid", (a, b, b, c), period)
    if shape == "trapezoid":
        return Membership("trapezoid", tuple(params), period)
    if shape == "left_shoulder":
        a, b = params
        return Membership("trapezoid", (-INF, -INF, a, b), period)
    if shape == "right_shoulder":
        a, b = params
        return Membership("trapezoid", (a, b, INF, INF), period)
    if shape == "interval":
        a, b = params
        return Membership("trapezoid", (a, a, b, b), period)
    if shape == "gaussian":
        return Membership("gaussian", tuple(params), period)
    raise ValueError(f"unknown shape {shape!r}")


def wrap(x, centre: float, period: float):
    """Bring an angle into [centre - period/2, centre + period/2)."""
    half = period / 2.0
    return centre + np.mod(x - centre + half, period) - half


def _edge(x: np.ndarray, start: float, end: float, *, rising: bool) -> np.ndarray:
    if rising:
        if math.isinf(start):
            return np.ones_like(x)
        if start == end:
            return np.where(x >= start, 1.0, 0.0)
        return (x - start) / (end - start)
    if math.isinf(end):
        return np.ones_like(x)
    if start == end:
        return np.where(x <= end, 1.0, 0.0)
    return (end - x) / (end - start)
