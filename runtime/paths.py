"""Trajectory families: a registry of planar polylines and the geometric queries on them.

A family is one `Family` entry in `FAMILIES`: a function of the parameters (width w,
height h, thickness t) giving the polyline of corners, whether it is closed, and how long
it dwells at its ends. Adding a family is adding one entry with `register_family`; no other
code looks at family names, it asks the `Path` instead (corners, segments, closest point,
tangent), which is what carttraj and preprocessing need.

Conventions: the plane is x (to the operator's right) and z (up), in metres, relative to the
path centre; closed paths run counter-clockwise as the operator sees them and start at their
first corner. Built-in families (corners listed in travel order, a = t/2):

- rectangle: (-w/2,-h/2) (w/2,-h/2) (w/2,h/2) (-w/2,h/2);
- triangle: right angle at (-w/2,-h/2), hypotenuse from (-w/2,h/2) to (w/2,-h/2);
- cross: plus sign in the w x h box with arms of thickness t, twelve corners from (-a,-h/2);
- pick: open, (-w/2,-h/2) up, across, down to (w/2,-h/2), then back the same way; each end
  holds a dwell of `dwell_fraction` of the period (pick and place).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .geometry import Closest, Segment, SegmentKind, as_point

__all__ = [
    "BOUNDS",
    "FAMILIES",
    "Family",
    "ParamBounds",
    "Path",
    "PathParams",
    "UnknownFamilyError",
    "clamp_params",
    "family_names",
    "get_family",
    "register_family",
]


class UnknownFamilyError(KeyError, ValueError):
    """A family name that is not in the registry; the message lists the valid ones."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


@dataclass(frozen=True)
class PathParams:
    """The parameters every family is a function of."""

    width: float = 0.20  # [m] w
    height: float = 0.15  # [m] h
    thickness: float = 0.04  # [m] t, used by the cross only


@dataclass(frozen=True)
class ParamBounds:
    """Allowed parameter ranges; thickness is further limited to min(w, h)/2."""

    width: tuple[float, float] = (0.10, 0.40)  # [m]
    height: tuple[float, float] = (0.08, 0.30)  # [m]
    thickness_min: float = 0.02  # [m]
    thickness_max_ratio: float = 0.5  # t <= ratio * min(w, h)


BOUNDS = ParamBounds()


def clamp_params(
    width: float, height: float, thickness: float, bounds: ParamBounds = BOUNDS
) -> tuple[PathParams, dict[str, tuple[float, float]]]:
    """Parameters clamped into bounds, and {name: (requested, used)} for those that moved."""
    w = float(np.clip(width, *bounds.width))
    h = float(np.clip(height, *bounds.height))
    t = float(np.clip(thickness, bounds.thickness_min, bounds.thickness_max_ratio * min(w, h)))
    clamped = {
        name: (float(asked), used)
        for name, asked, used in (("width", width, w), ("height", height, h),
                                  ("thickness", thickness, t))
        if not np.isclose(asked, used, rtol=0.0, atol=1e-12)
    }
    return PathParams(w, h, t), clamped


@dataclass(frozen=True)
class Family:
    """One trajectory family: how to draw it from the parameters, and how to time it."""

    name: str
    corners: Callable[[PathParams], np.ndarray]  # (N, 2) corners in travel order, [m]
    closed: bool = True
    dwell_fraction: float = 0.0  # open paths: share of the period held still at each end


FAMILIES: dict[str, Family] = {}


def register_family(family: Family) -> Family:
    """Add (or replace) a family; returns it so it can be used as a one-liner."""
    if not family.closed and not 0.0 <= family.dwell_fraction < 0.5:
        raise ValueError(f"dwell_fraction must be in [0, 0.5), got {family.dwell_fraction}")
    FAMILIES[family.name] = family
    return family


def family_names() -> tuple[str, ...]:
    return tuple(FAMILIES)


def get_family(name: str) -> Family:
    try:
        return FAMILIES[name]
    except KeyError:
        valid = ", ".join(sorted(FAMILIES))
        raise UnknownFamilyError(f"unknown family {name!r}; valid families: {valid}") from None


def _rectangle(p: PathParams) -> np.ndarray:
    w, h = p.width / 2, p.height / 2
    return np.array([(-w, -h), (w, -h), (w, h), (-w, h)])


def _triangle(p: PathParams) -> np.ndarray:
    w, h = p.width / 2, p.height / 2
    return np.array([(-w, -h), (w, -h), (-w, h)])


def _cross(p: PathParams) -> np.ndarray:
    w, h, a = p.width / 2, p.height / 2, p.thickness / 2
    return np.array([(-a, -h), (a, -h), (a, -a), (w, -a), (w, a), (a, a),
                     (a, h), (-a, h), (-a, a), (-w, a), (-w, -a), (-a, -a)])


def _pick(p: PathParams) -> np.ndarray:
    w, h = p.width / 2, p.height / 2
    return np.array([(-w, -h), (-w, h), (w, h), (w, -h)])


register_family(Family("rectangle", _rectangle))
register_family(Family("triangle", _triangle))
register_family(Family("cross", _cross))
register_family(Family("pick", _pick, closed=False, dwell_fraction=0.1))


class Path:
    """A polyline in the path plane with the queries preprocessing and carttraj need.

    `corners` are absolute (centre included). Arc length `s` starts at the first corner and
    runs in the direction of travel (for an open path, the outbound direction).
    """

    def __init__(self, corners: np.ndarray, *, closed: bool, family: str = "",
                 params: PathParams | None = None, center: object = (0.0, 0.0),
                 dwell_fraction: float = 0.0) -> None:
        self.corners = np.array(corners, dtype=float).reshape(-1, 2)
        if len(self.corners) < 2:
            raise ValueError("a path needs at least two corners")
        self.closed = closed
        self.family = family
        self.params = params if params is not None else PathParams()
        self.center = as_point(center)
        self.dwell_fraction = dwell_fraction
        ends = np.roll(self.corners, -1, axis=0) if closed else self.corners[1:]
        segments, s = [], 0.0
        for a, b in zip(self.corners, ends, strict=False):
            segments.append(Segment(a, b, s))
            s += segments[-1].length
        self.segments: tuple[Segment, ...] = tuple(segments)
        self.length = s  # [m] perimeter (closed) or one-way length (open)

    @classmethod
    def from_family(cls, family: str, params: PathParams, *,
                    center: object = (0.0, 0.0)) -> Path:
        fam = get_family(family)
        c = as_point(center)
        return cls(fam.corners(params) + c, closed=fam.closed, family=fam.name,
                   params=params, center=c, dwell_fraction=fam.dwell_fraction)

    def __repr__(self) -> str:
        p = self.params
        return (f"Path({self.family!r}, w={p.width:.3f}, h={p.height:.3f}, "
                f"t={p.thickness:.3f}, closed={self.closed})")

    @property
    def signed_area(self) -> float:
        """Shoelace area of the corner polygon: positive when counter-clockwise."""
        x, z = self.corners[:, 0], self.corners[:, 1]
        return 0.5 * float(np.dot(x, np.roll(z, -1)) - np.dot(z, np.roll(x, -1)))

    def _segment_at(self, s: float) -> tuple[Segment, float]:
        s = s % self.length if self.closed else float(np.clip(s, 0.0, self.length))
        for seg in self.segments:
            if s <= seg.s0 + seg.length:
                return seg, s - seg.s0
        return self.segments[-1], self.segments[-1].length

    def point_at(self, s: float) -> np.ndarray:
        """The point at arc length `s` (wrapped for closed paths, clipped for open ones)."""
        seg, u = self._segment_at(s)
        return seg.start + u * seg.direction

    def tangent_at(self, s: float) -> np.ndarray:
        """Unit direction of travel at arc length `s` (outbound for open paths)."""
        return self._segment_at(s)[0].direction

    def closest(self, point: object) -> Closest:
        """The closest point of the path to `point`, and its arc length."""
        p = as_point(point)
        best: Closest | None = None
        for i, seg in enumerate(self.segments):
            on, u, d = seg.closest(p)
            if best is None or d < best.distance - 1e-12:
                best = Closest(on, seg.s0 + u, d, i)
        assert best is not None
        return best

    def nearest_segment(self, point: object) -> Segment:
        return self.segments[self.closest(point).segment]

    def segment_kind(self, point: object) -> SegmentKind:
        """Orientation of the segment nearest to `point`."""
        return self.nearest_segment(point).kind

    def tangent_at_point(self, point: object) -> np.ndarray:
        """Direction of travel on the segment nearest to `point`."""
        return self.nearest_segment(point).direction

    def outward_normal(self, point: object) -> np.ndarray:
        """Unit outward normal of the segment nearest to `point`.

        Closed paths: the normal on the outer side of the travel direction (right-hand for a
        counter-clockwise lap). Open paths: the normal pointing away from the corners' mean.
        """
        seg = self.nearest_segment(point)
        normal = np.array([seg.direction[1], -seg.direction[0]])
        if self.closed:
            return normal if self.signed_area >= 0 else -normal
        away = (seg.start + seg.end) / 2 - self.corners.mean(axis=0)
        return normal if np.dot(normal, away) >= 0 else -normal

    def corner_distance(self, point: object) -> float:
        """[m] distance from `point` to the nearest corner of this path."""
        return float(np.min(np.linalg.norm(self.corners - as_point(point), axis=1)))
