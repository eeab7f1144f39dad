"""Paths: a family drawn with parameter values, and the geometric queries on it.

Families are declared in rule files (`family ... { ... }`, see docs/language.md); this module
knows none of them. `FamilyCatalog` holds a checked program's families and parameters and
turns a family name and parameter values into a `Path`: clamped to the declared ranges and
the family's limits, drawn about a centre, and cached. A `Path` is a polyline (arcs drawn as
runs of short edges) with the queries that carttraj and preprocessing need: closest point,
tangents, outward normals, corners, and the declared segment an edge belongs to.

Conventions: the plane is x (to the operator's right) and z (up), in metres; closed paths
run counter-clockwise as the operator sees them and start at their first vertex.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from functools import cache

import numpy as np

from nudge.dsl import Program, load_program
from nudge.dsl.families import DrawError, Drawing, DrawnPiece, Family

from .geometry import Closest, Segment, SegmentKind, as_point

__all__ = [
    "FamilyCatalog",
    "Path",
    "PathParams",
    "RuleRuntimeError",
    "UnknownFamilyError",
    "shipped_catalog",
]


class UnknownFamilyError(KeyError, ValueError):
    """A family name that is not in the catalogue; the message lists the valid ones."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


class RuleRuntimeError(RuntimeError):
    """Something a rule file declared failed at run time (a family that cannot be drawn at
    values the checker's grid did not try); `span` points at the declaration."""

    def __init__(self, message: str, span=None):
        super().__init__(message)
        self.span = span

    def render(self) -> str:
        if self.span is None:
            return str(self)
        return f"{self.span.path}:{self.span.line}:{self.span.column}: {self}"


class PathParams(Mapping[str, float]):
    """Parameter values by name [SI]: immutable, hashable, and readable as attributes."""

    __slots__ = ("_items", "_map")

    def __init__(self, values: Mapping[str, float] | None = None, **more: float) -> None:
        merged = {**(values or {}), **more}
        items = tuple(sorted((k, float(v)) for k, v in merged.items()))
        object.__setattr__(self, "_items", items)
        object.__setattr__(self, "_map", dict(items))

    def __getitem__(self, name: str) -> float:
        return self._map[name]

    def __getattr__(self, name: str) -> float:
        if name.startswith("_"):
            raise AttributeError(name)
        try:
            return self._map[name]
        except KeyError:
            raise AttributeError(name) from None

    def __setattr__(self, name, value):
        raise AttributeError("PathParams is immutable; use replace()")

    def __iter__(self) -> Iterator[str]:
        return (key for key, _ in self._items)

    def __len__(self) -> int:
        return len(self._items)

    def __hash__(self) -> int:
        return hash(self._items)

    def __eq__(self, other: object) -> bool:
        if isinstance(other, PathParams):
            return self._items == other._items
        return isinstance(other, Mapping) and dict(self) == dict(other)

    def __repr__(self) -> str:
        return "PathParams(" + ", ".join(f"{k}={v:.4g}" for k, v in self._items) + ")"

    def replace(self, **changes: float) -> PathParams:
        return PathParams({**dict(self), **changes})


class Path:
    """A polyline in the path plane with the queries preprocessing and carttraj need.

    `vertices` are absolute (centre included); `corners` are the vertices declared as corners.
    Arc length `s` starts at the first vertex and runs in the direction of travel (for an
    open path, the outbound direction). `pieces` are the declared segments, each a run of
    edges; `smooth` marks joints inside a curve, which the lap traces without a corner.
    """

    def __init__(self, vertices: np.ndarray, *, closed: bool, family: str = "",
                 params: Mapping[str, float] | None = None, center: object = (0.0, 0.0),
                 dwell_fraction: float = 0.0, drawing: Drawing | None = None) -> None:
        self.vertices = np.array(vertices, dtype=float).reshape(-1, 2)
        if len(self.vertices) < 2:
            raise ValueError("a path needs at least two vertices")
        self.closed = closed
        self.family = family
        self.params = params if isinstance(params, PathParams) else PathParams(params or {})
        self.center = as_point(center)
        self.dwell_fraction = dwell_fraction
        n_edges = len(self.vertices) if closed else len(self.vertices) - 1
        if drawing is None:
            corner = np.ones(len(self.vertices), dtype=bool)
            self.smooth = np.zeros(len(self.vertices), dtype=bool)
            self.edge_piece = np.arange(n_edges)
            self.corner_names: tuple[str, ...] = ()
            pieces = None
        else:
            corner, self.smooth = drawing.corner, drawing.smooth
            self.edge_piece, self.corner_names = drawing.edge_piece, drawing.corner_names
            pieces = drawing.pieces
        self.corners = self.vertices[corner]
        ends = np.roll(self.vertices, -1, axis=0) if closed else self.vertices[1:]
        starts = self.vertices if closed else self.vertices[:-1]
        segments, s = [], 0.0
        for a, b in zip(starts, ends, strict=True):
            segments.append(Segment(a, b, s))
            s += segments[-1].length
        self.segments: tuple[Segment, ...] = tuple(segments)
        self.length = s  # [m] perimeter (closed) or one-way length (open)
        if pieces is None:
            pieces = tuple(DrawnPiece(None, i, 1, False, seg.length, i)
                           for i, seg in enumerate(segments))
        self.pieces: tuple[DrawnPiece, ...] = pieces
        rel = self.vertices - self.center
        self.scale = float(min(np.ptp(rel[:, 0]), np.ptp(rel[:, 1])))  # [m] bounding box
        # edge arrays for vectorised closest-point queries
        self._starts, self._deltas = starts, ends - starts
        self._len2 = np.maximum(np.sum(self._deltas**2, axis=1), 1e-30)
        x, z = self.vertices[:, 0], self.vertices[:, 1]
        self._area = 0.5 * float(np.dot(x, np.roll(z, -1)) - np.dot(z, np.roll(x, -1)))
        # the last query point's closest point and distance to every edge: an impulse asks
        # several questions of one point
        self._last: tuple[tuple[float, float], Closest, np.ndarray] | None = None

    @classmethod
    def from_drawing(cls, drawing: Drawing, params: Mapping[str, float], *,
                     center: object = (0.0, 0.0)) -> Path:
        c = as_point(center)
        return cls(drawing.vertices + c, closed=drawing.closed, family=drawing.family,
                   params=params, center=c, dwell_fraction=drawing.dwell, drawing=drawing)

    @classmethod
    def from_family(cls, family: str, params: Mapping[str, float], *,
                    center: object = (0.0, 0.0), catalog: FamilyCatalog | None = None) -> Path:
        """A family of `catalog` (default: the shipped rule files') drawn with `params`,
        clamped like carttraj clamps them."""
        catalog = catalog if catalog is not None else shipped_catalog()
        clamped, _ = catalog.clamp(family, params)
        return catalog.path(family, clamped, center=center)

    def __repr__(self) -> str:
        values = ", ".join(f"{k}={v:.3f}" for k, v in self.params.items())
        return f"Path({self.family!r}, {values}, closed={self.closed})"

    @property
    def signed_area(self) -> float:
        """Shoelace area of the vertex polygon: positive when counter-clockwise."""
        return self._area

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

    def _query(self, point: object) -> tuple[Closest, np.ndarray]:
        p = as_point(point)
        key = (float(p[0]), float(p[1]))
        if self._last is not None and self._last[0] == key:
            return self._last[1], self._last[2]
        u = np.clip(np.sum((p - self._starts) * self._deltas, axis=1) / self._len2, 0.0, 1.0)
        on = self._starts + u[:, None] * self._deltas
        d = np.hypot(*(p - on).T)
        i = _first_nearest(d)
        seg = self.segments[i]
        best = Closest(on[i], seg.s0 + float(u[i]) * seg.length, float(d[i]), i)
        self._last = (key, best, d)
        return best, d

    def closest(self, point: object) -> Closest:
        """The closest point of the path to `point`, and its arc length (first edge on ties:
        a point beyond a corner is as near to both of its edges)."""
        return self._query(point)[0]

    def distance(self, point: object) -> float:
        """[m] from `point` to the nearest point of the path."""
        return self.closest(point).distance

    def nearest_segment(self, point: object) -> Segment:
        """The polyline edge nearest to `point`."""
        return self.segments[self.closest(point).segment]

    def nearest_piece(self, point: object) -> DrawnPiece:
        """The declared segment holding the edge nearest to `point`."""
        return self.pieces[int(self.edge_piece[self.closest(point).segment])]

    def nearest_named_piece(self, point: object) -> DrawnPiece:
        """The named segment nearest to `point`; a tie (a point beyond a corner is as near
        to both of its segments) goes to the segment the family names first."""
        named = [(self.piece_distance(p, point)[0], p.order, p) for p in self.pieces
                 if p.name is not None]
        best = min(d for d, _, _ in named)
        return min((order, p) for d, order, p in named if d <= best + TIE)[1]

    def piece_distance(self, piece: DrawnPiece, point: object) -> tuple[float, Segment]:
        """[m] from `point` to a declared segment, and that segment's edge nearest to it."""
        d = self._query(point)[1][piece.first:piece.first + piece.count]
        i = _first_nearest(d)
        return float(d[i]), self.segments[piece.first + i]

    def segment_kind(self, point: object) -> SegmentKind:
        """Orientation of the declared segment nearest to `point` (curved for an arc)."""
        if self.nearest_piece(point).arc:
            return SegmentKind.CURVED
        return self.nearest_segment(point).kind

    def tangent_at_point(self, point: object) -> np.ndarray:
        """Direction of travel on the edge nearest to `point`."""
        return self.nearest_segment(point).direction

    def outward_normal(self, point: object) -> np.ndarray:
        """Unit outward normal of the edge nearest to `point`.

        Closed paths: the normal on the outer side of the travel direction (right-hand for a
        counter-clockwise lap). Open paths: the normal pointing away from the vertices' mean.
        """
        seg = self.nearest_segment(point)
        normal = np.array([seg.direction[1], -seg.direction[0]])
        if self.closed:
            return normal if self.signed_area >= 0 else -normal
        away = (seg.start + seg.end) / 2 - self.vertices.mean(axis=0)
        return normal if np.dot(normal, away) >= 0 else -normal

    def corner_distance(self, point: object) -> float:
        """[m] from `point` to the nearest corner of this path (infinite without corners)."""
        if len(self.corners) == 0:
            return math.inf
        return float(np.min(np.linalg.norm(self.corners - as_point(point), axis=1)))

    def nearest_corner(self, point: object) -> int:
        """Index (into `corners` and `corner_names`) of the corner nearest to `point`."""
        return int(np.argmin(np.linalg.norm(self.corners - as_point(point), axis=1)))


TIE = 1e-12  # [m] distances closer than this are a tie, decided by order


def _first_nearest(distances: np.ndarray) -> int:
    return int(np.argmax(distances <= distances.min() + TIE))


class FamilyCatalog:
    """A program's families and parameters, ready to draw: what carttraj draws from."""

    def __init__(self, program: Program) -> None:
        self.program = program
        self.families: dict[str, Family] = dict(program.families)
        self.parameters = dict(program.parameters)
        self._paths: dict[tuple, Path] = {}
        self._clamped: dict[tuple, tuple[PathParams, dict]] = {}

    def names(self) -> tuple[str, ...]:
        return tuple(self.families)

    def get(self, name: str) -> Family:
        try:
            return self.families[name]
        except KeyError:
            valid = ", ".join(sorted(self.families))
            raise UnknownFamilyError(f"unknown family {name!r}; valid families: {valid}") \
                from None

    def defaults(self) -> PathParams:
        return PathParams({n: p.default_value for n, p in self.parameters.items()})

    def color(self, name: str) -> str | None:
        return self.get(name).color

    def clamp(self, family: str, values: Mapping[str, float]
              ) -> tuple[PathParams, dict[str, tuple[float, float]]]:
        """Values clamped into the declared ranges, then the family's limits; and
        {name: (requested, used)} for those that moved. Cached: features ask per impulse."""
        key = (family, values if isinstance(values, PathParams) else PathParams(values))
        cached = self._clamped.get(key)
        if cached is None:
            if len(self._clamped) > 1024:
                self._clamped.clear()
            cached = self._clamped[key] = self._clamp(family, values)
        return cached[0], dict(cached[1])

    def _clamp(self, family: str, values: Mapping[str, float]
               ) -> tuple[PathParams, dict[str, tuple[float, float]]]:
        asked = {**dict(self.defaults()), **dict(values)}
        used = {}
        for name, value in asked.items():
            if name in self.parameters:
                low, high = self.parameters[name].bounds
                value = min(max(value, low), high)
            used[name] = float(value)
        fam = self.get(family)
        try:
            used = fam.clamp(used)
        except (ArithmeticError, ValueError) as error:
            raise RuleRuntimeError(f"family '{family}': a limit cannot be computed at "
                                   f"{_values(used)}: {error}", fam.decl.name.span) from None
        moved = {name: (float(asked[name]), used[name]) for name in used
                 if not math.isclose(asked[name], used[name], rel_tol=0.0, abs_tol=1e-12)}
        return PathParams(used), moved

    def path(self, family: str, params: Mapping[str, float], *,
             center: object = (0.0, 0.0)) -> Path:
        """The family drawn with (clamped) `params` about `center`; cached."""
        c = as_point(center)
        key = (family, params if isinstance(params, PathParams) else PathParams(params),
               float(c[0]), float(c[1]))
        path = self._paths.get(key)
        if path is None:
            fam = self.get(family)
            try:
                drawing = fam.draw(key[1])
            except DrawError as error:
                raise RuleRuntimeError(f"family '{family}' cannot be drawn at "
                                       f"{_values(key[1])}: {error}", error.span) from None
            except (ArithmeticError, ValueError) as error:
                raise RuleRuntimeError(f"family '{family}' cannot be drawn at "
                                       f"{_values(key[1])}: {error}",
                                       fam.decl.name.span) from None
            if len(self._paths) > 256:
                self._paths.clear()
            path = self._paths[key] = Path.from_drawing(drawing, key[1], center=c)
        return path


def _values(params: Mapping[str, float]) -> str:
    return ", ".join(f"{name} = {value:.6g} m" for name, value in sorted(params.items()))


@cache
def shipped_catalog() -> FamilyCatalog:
    """The catalogue of the rule files the package ships."""
    from nudge.rules import rules_dir

    return FamilyCatalog(load_program([rules_dir()]))
