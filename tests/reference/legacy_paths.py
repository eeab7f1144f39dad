"""The path queries as the project computed them before families moved into rule files.

A frozen copy of the old `Path` and `Segment` (runtime/paths.py and runtime/geometry.py at
the last commit with families in Python), so that the old feature code runs on exactly the
old geometry: the reference of tests/runtime/test_feature_parity.py and the "before" of
benches/bench_preprocessing.py. Not used by the package.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nudge.runtime.geometry import AXIS_TOLERANCE_DEG, SegmentKind, as_point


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

    @property
    def length(self) -> float:
        return float(np.linalg.norm(self.end - self.start))

    @property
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


class Path:
    """A polyline in the path plane with the queries preprocessing and carttraj need.

    `corners` are absolute (centre included). Arc length `s` starts at the first corner and
    runs in the direction of travel (for an open path, the outbound direction).
    """

    def __init__(self, corners: np.ndarray, *, closed: bool, family: str = "",
                 params=None, center: object = (0.0, 0.0),
                 dwell_fraction: float = 0.0) -> None:
        self.corners = np.array(corners, dtype=float).reshape(-1, 2)
        if len(self.corners) < 2:
            raise ValueError("a path needs at least two corners")
        self.closed = closed
        self.family = family
        self.params = params
        self.center = as_point(center)
        self.dwell_fraction = dwell_fraction
        ends = np.roll(self.corners, -1, axis=0) if closed else self.corners[1:]
        segments, s = [], 0.0
        for a, b in zip(self.corners, ends, strict=False):
            segments.append(Segment(a, b, s))
            s += segments[-1].length
        self.segments: tuple[Segment, ...] = tuple(segments)
        self.length = s  # [m] perimeter (closed) or one-way length (open)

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
