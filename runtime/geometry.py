"""Planar geometry shared by the path families, carttraj and preprocessing.

Everything here works in the vertical plane of the path: x to the operator's right, z up, in
metres. Points and vectors are length-2 numpy arrays. The functions are small and free of
state so that both the trajectory generator and the impulse features use the same
definitions of "closest point", "nearest corner" and "angle between".
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum
from functools import cached_property

import numpy as np

__all__ = [
    "Closest",
    "Segment",
    "SegmentKind",
    "as_point",
    "line_angle_deg",
    "signed_angle_deg",
    "wrap_deg",
]

# An orientation closer than this to an axis counts as that axis (a hypotenuse never does).
AXIS_TOLERANCE_DEG = 1.0  # [deg]


class SegmentKind(StrEnum):
    """Orientation of a path segment, as the fuzzy rules name it."""

    HORIZONTAL = "horizontal"
    VERTICAL = "vertical"
    DIAGONAL = "diagonal"
    CURVED = "curved"  # a piece drawn as an arc


def as_point(value: object) -> np.ndarray:
    """A float array of shape (2,), or a ValueError that says what was expected."""
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.shape != (2,):
        raise ValueError(f"expected a planar [x, z] pair, got shape {np.shape(value)}")
    return arr


def wrap_deg(angle: float) -> float:
    """An angle in degrees wrapped to [-180, 180)."""
    return (angle + 180.0) % 360.0 - 180.0


def signed_angle_deg(reference: np.ndarray, vector: np.ndarray) -> float:
    """Counter-clockwise angle from `reference` to `vector`, in degrees in [-180, 180)."""
    perp = reference[0] * vector[1] - reference[1] * vector[0]
    dot = reference[0] * vector[0] + reference[1] * vector[1]
    return wrap_deg(math.degrees(math.atan2(perp, dot)))


def line_angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    """Unsigned angle between the lines along `a` and `b`, in degrees in [0, 90]."""
    angle = abs(signed_angle_deg(a, b))
    return min(angle, 180.0 - angle)


@dataclass(frozen=True)
class Closest:
    """The closest point of a path to a query point."""

    point: np.ndarray  # [m] the point on the path
    s: float  # [m] arc length from the path's first corner
    distance: float  # [m] from the query point
    segment: int  # index of the segment that holds `point`


@dataclass(frozen=True, eq=False)
class Segment:
    """A straight piece of a path from `start` to `end`, travelled in that direction."""

    start: np.ndarray
    end: np.ndarray
    s0: float = 0.0  # [m] arc length of `start` along the path

    @cached_property
    def length(self) -> float:
        return float(np.linalg.norm(self.end - self.start))

    @cached_property
    def direction(self) -> np.ndarray:
        """Unit vector from start to end (the direction of travel)."""
        return (self.end - self.start) / self.length

    @property
    def kind(self) -> SegmentKind:
        angle = abs(math.degrees(math.atan2(*self.direction[::-1])))
        if min(angle, 180.0 - angle) <= AXIS_TOLERANCE_DEG:
            return SegmentKind.HORIZONTAL
        if abs(angle - 90.0) <= AXIS_TOLERANCE_DEG:
            return SegmentKind.VERTICAL
        return SegmentKind.DIAGONAL

    def closest(self, point: np.ndarray) -> tuple[np.ndarray, float, float]:
        """(closest point, distance along the segment, distance to the query point)."""
        d = self.end - self.start
        u = float(np.clip(np.dot(point - self.start, d) / np.dot(d, d), 0.0, 1.0))
        on = self.start + u * d
        return on, u * self.length, float(np.linalg.norm(point - on))

    def distance(self, point: np.ndarray) -> float:
        return self.closest(point)[2]
