"""Units: every quantity in a rule file is converted to SI, and its dimension is checked.

A dimension is a vector of exponents over (metre, kilogram, second, radian). Angles get their
own base although SI calls them dimensionless: confusing degrees with metres, or with a plain
ratio, is exactly the mistake a rule author makes, so we want it reported.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass
from functools import lru_cache

Dimension = tuple[int, int, int, int]  # m, kg, s, rad

DIMENSIONLESS: Dimension = (0, 0, 0, 0)
LENGTH: Dimension = (1, 0, 0, 0)
MASS: Dimension = (0, 1, 0, 0)
TIME: Dimension = (0, 0, 1, 0)
ANGLE: Dimension = (0, 0, 0, 1)
FORCE: Dimension = (1, 1, -2, 0)
FREQUENCY: Dimension = (0, 0, -1, 0)


@dataclass(frozen=True, slots=True)
class Unit:
    symbol: str
    scale: float  # SI value of one of this unit
    dimension: Dimension


_BASE: dict[str, tuple[float, Dimension]] = {
    "m": (1.0, LENGTH),
    "cm": (1e-2, LENGTH),
    "mm": (1e-3, LENGTH),
    "km": (1e3, LENGTH),
    "s": (1.0, TIME),
    "ms": (1e-3, TIME),
    "min": (60.0, TIME),
    "h": (3600.0, TIME),
    "N": (1.0, FORCE),
    "kN": (1e3, FORCE),
    "kg": (1.0, MASS),
    "g": (1e-3, MASS),
    "Hz": (1.0, FREQUENCY),
    "rad": (1.0, ANGLE),
    "deg": (math.pi / 180.0, ANGLE),
    "percent": (1e-2, DIMENSIONLESS),
}

UNIT_SYMBOLS: tuple[str, ...] = tuple(_BASE)

_NAMES: dict[Dimension, str] = {
    DIMENSIONLESS: "dimensionless",
    LENGTH: "length",
    MASS: "mass",
    TIME: "time",
    ANGLE: "angle",
    FORCE: "force",
    FREQUENCY: "frequency",
    (1, 0, -1, 0): "speed",
    (0, 0, -1, 1): "angular speed",
    (1, 1, -3, 0): "force rate",
    (0, 1, -2, 0): "stiffness",
}


class UnitError(ValueError):
    """An unknown unit symbol (the grammar lets through only known ones, so rarely seen)."""


@lru_cache(maxsize=1024)
def parse_unit(symbol: str | None) -> Unit:
    """`None` (a bare number) is dimensionless; `a/b` and `/b` divide. Kept by symbol (a
    unit is immutable): a large network's checker asks it of every number."""
    if symbol is None:
        return Unit("", 1.0, DIMENSIONLESS)
    numerator, _, denominator = symbol.partition("/")
    scale, dim = 1.0, DIMENSIONLESS
    if numerator:
        scale, dim = _lookup(numerator)
    if denominator:
        d_scale, d_dim = _lookup(denominator)
        scale /= d_scale
        dim = tuple(a - b for a, b in zip(dim, d_dim, strict=True))  # type: ignore[assignment]
    return Unit(symbol, scale, dim)


def _lookup(symbol: str) -> tuple[float, Dimension]:
    try:
        return _BASE[symbol]
    except KeyError:
        raise UnitError(f"unknown unit '{symbol}'; known units: {', '.join(_BASE)}") from None


def describe(dimension: Dimension) -> str:
    """A word for a dimension where there is one, else its exponents over m, kg, s, rad."""
    if dimension in _NAMES:
        return _NAMES[dimension]
    parts = [
        f"{base}^{power}" if power != 1 else base
        for base, power in zip(("m", "kg", "s", "rad"), dimension, strict=True)
        if power
    ]
    return " ".join(parts)


_COMPOUND_EXAMPLES: dict[Dimension, str] = {
    (1, 0, -1, 0): "m/s",
    (0, 0, -1, 1): "deg/s",
    (1, 1, -3, 0): "N/s",
    (0, 1, -2, 0): "N/m",
}


def example_unit(dimension: Dimension) -> str:
    """A unit a person could write for this dimension, for error messages."""
    if dimension in _COMPOUND_EXAMPLES:
        return _COMPOUND_EXAMPLES[dimension]
    for symbol, (scale, dim) in _BASE.items():
        if dim == dimension and scale == 1.0:
            return symbol
    for symbol, (_, dim) in _BASE.items():
        if dim == dimension:
            return symbol
    return "no unit" if dimension == DIMENSIONLESS else f"units of {describe(dimension)}"


# How people write units that the language spells otherwise.
_ALIASES: dict[str, str] = {
    "sec": "s", "secs": "s", "second": "s", "seconds": "s", "msec": "ms",
    "millisecond": "ms", "milliseconds": "ms", "mins": "min", "minute": "min",
    "minutes": "min", "hr": "h", "hrs": "h", "hour": "h", "hours": "h",
    "meter": "m", "meters": "m", "metre": "m", "metres": "m", "centimeter": "cm",
    "centimeters": "cm", "centimetre": "cm", "centimetres": "cm", "millimeter": "mm",
    "millimeters": "mm", "millimetre": "mm", "millimetres": "mm", "degree": "deg",
    "degrees": "deg", "degs": "deg", "radian": "rad", "radians": "rad", "rads": "rad",
    "newton": "N", "newtons": "N", "kilonewton": "kN", "kilonewtons": "kN",
    "hertz": "Hz", "gram": "g", "grams": "g", "kilogram": "kg", "kilograms": "kg",
    "pct": "percent", "per_cent": "percent",
}


def unit_suggestion_is_certain(word: str) -> bool:
    """Whether `suggest_unit(word)` is sure (a known alias, or the one unit spelled so in
    another case) rather than a near spelling, which may be of another dimension (`cms` is
    close to `ms`, a time)."""
    return word in _ALIASES or word.lower() in _ALIASES or _plural(word) is not None or \
        len([s for s in _BASE if s.lower() == word.lower()]) == 1


def _plural(word: str) -> str | None:
    """The unit a plural spelling names (`cms`, `degs`, `secs`), if it is one."""
    if len(word) > 2 and word.endswith("s"):
        single = word[:-1]
        if single in _BASE:
            return single
        return _ALIASES.get(single)
    return None


def suggest_unit(word: str) -> str | None:
    """The one unit a mistyped unit most likely means (`sec` is `s`), or None."""
    if word in _ALIASES:
        return _ALIASES[word]
    if _plural(word) is not None:
        return _plural(word)
    by_case = [s for s in _BASE if s.lower() == word.lower()]
    if len(by_case) == 1:
        return by_case[0]
    if word.lower() in _ALIASES:
        return _ALIASES[word.lower()]
    close = difflib.get_close_matches(word, list(_BASE) + list(_ALIASES), n=1, cutoff=0.75)
    return _ALIASES.get(close[0], close[0]) if close else None
