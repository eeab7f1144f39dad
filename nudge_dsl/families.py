"""A checked trajectory family, and how it is drawn for given parameter values.

A family is data: vertices in travel order as compiled expressions of the parameters, the
pieces between consecutive vertices (straight, or an arc about a centre), names for corners
and segments that computed features can refer to, limits on its parameters, and its timing.
`Family.draw(params)` turns it into a `Drawing`, a polyline that the runtime traces and
queries; arcs become runs of short edges whose joints are marked smooth.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from . import ast
from .expressions import Closure
from .planar import TINY, ArcError, arc_points


class DrawError(ValueError):
    """A family that cannot be drawn at some parameter values; `span` is where to point."""

    def __init__(self, message: str, span: ast.Span):
        super().__init__(message)
        self.span = span


@dataclass(frozen=True, slots=True)
class FamilyVertex:
    name: str
    corner: bool
    x: Closure
    z: Closure
    decl: ast.VertexDecl


@dataclass(frozen=True, slots=True)
class FamilyPiece:
    """The piece from vertex i to vertex i + 1; named when a `segment` statement names it."""

    name: str | None
    around: tuple[Closure, Closure] | None
    decl: ast.SegmentDecl | None


@dataclass(frozen=True, slots=True)
class FamilyLimit:
    parameter: str
    side: str  # "most" or "least"
    bound: Closure
    decl: ast.LimitDecl


@dataclass(frozen=True, slots=True)
class DrawnPiece:
    """One declared piece of a drawing: edges first .. first + count - 1 of the polyline."""

    name: str | None
    first: int
    count: int
    arc: bool
    length: float  # [m]
    order: int  # place of its `segment` statement in the family (ties go to the first)


@dataclass(frozen=True, slots=True, eq=False)
class Drawing:
    """A family drawn about the origin: the polyline and what each vertex and edge means."""

    family: str
    closed: bool
    vertices: np.ndarray  # (M, 2) [m], in travel order
    corner: np.ndarray  # (M,) bool: a declared corner
    smooth: np.ndarray  # (M,) bool: a joint inside a curve, traced without a corner
    pieces: tuple[DrawnPiece, ...]
    edge_piece: np.ndarray  # (E,) int: the declared piece each polyline edge belongs to
    corner_names: tuple[str, ...]
    dwell: float  # share of the period held at each end of an open path


@dataclass(frozen=True, slots=True)
class Family:
    name: str
    doc: str | None
    closed: bool
    uses: tuple[str, ...]
    dwell: float
    color: str | None
    vertices: tuple[FamilyVertex, ...]
    pieces: tuple[FamilyPiece, ...]
    limits: tuple[FamilyLimit, ...]
    decl: ast.FamilyDecl

    @property
    def corner_names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.vertices if v.corner)

    @property
    def segment_names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.pieces if p.name is not None)

    def clamp(self, params: Mapping[str, float]) -> dict[str, float]:
        """The parameters with this family's limits applied, in the order written."""
        out = dict(params)
        for limit in self.limits:
            bound = _value(limit.bound, out, f"the limit on '{limit.parameter}'", limit.decl)
            value = out[limit.parameter]
            out[limit.parameter] = min(value, bound) if limit.side == "most" else max(value,
                                                                                     bound)
        return out

    def draw(self, params: Mapping[str, float]) -> Drawing:
        """The polyline for these (already clamped) parameters; `DrawError` if it has none."""
        points = [np.array([_value(v.x, params, f"the x of '{v.name}'", v.decl),
                            _value(v.z, params, f"the z of '{v.name}'", v.decl)])
                  for v in self.vertices]
        n = len(points)
        out: list[np.ndarray] = [points[0]]
        corner, smooth = [self.vertices[0].corner], [False]
        pieces: list[DrawnPiece] = []
        edge_piece: list[int] = []
        count = n if self.closed else n - 1
        for i in range(count):
            start, end = points[i], points[(i + 1) % n]
            piece = self.pieces[i]
            where = piece.decl.span if piece.decl is not None else self.vertices[
                (i + 1) % n].decl.span
            if np.hypot(*(end - start)) < TINY:
                raise DrawError(f"the piece from '{self.vertices[i].name}' to "
                                f"'{self.vertices[(i + 1) % n].name}' has no length", where)
            if piece.around is not None:
                centre = np.array([_value(c, params, f"the centre of '{piece.name}'",
                                          piece.decl) for c in piece.around])
                try:
                    run = arc_points(start, end, centre)
                except ArcError as error:
                    raise DrawError(f"the arc '{piece.name}' cannot be drawn: {error}",
                                    where) from None
            else:
                run = end[None, :]
            chain = np.vstack([start[None, :], run])
            length = float(np.sum(np.hypot(*np.diff(chain, axis=0).T)))
            order = self.decl.segments.index(piece.decl) if piece.decl is not None else 10**6
            pieces.append(DrawnPiece(piece.name, len(edge_piece), len(run),
                                     piece.around is not None, length, order))
            edge_piece.extend([i] * len(run))
            for k, p in enumerate(run):
                last = k == len(run) - 1
                out.append(p)
                corner.append(last and self.vertices[(i + 1) % n].corner)
                smooth.append(not last and piece.around is not None)
        if self.closed:  # the last point repeats the first vertex
            out.pop()
            corner.pop()
            smooth.pop()
        vertices = np.array(out)
        smooth_arr = np.array(smooth)
        # a `point` (not a corner) where an arc meets something is traced as a smooth joint
        for index, vertex in enumerate(self.vertices):
            if vertex.corner:
                continue
            j = _vertex_position(pieces, index, self.closed, len(vertices))
            before = pieces[index - 1] if (index > 0 or self.closed) else None
            after = pieces[index] if index < len(pieces) else None
            if (before is not None and before.arc) or (after is not None and after.arc):
                smooth_arr[j] = True
        return Drawing(self.name, self.closed, vertices, np.array(corner), smooth_arr,
                       tuple(pieces), np.array(edge_piece, dtype=int), self.corner_names,
                       self.dwell)


def _value(expr, params: Mapping[str, float], what: str, decl) -> float:
    """An expression's value, or a `DrawError` at its declaration saying why there is none."""
    try:
        value = float(expr(params, None))
    except ZeroDivisionError:
        raise DrawError(f"{what} cannot be computed: it divides by zero", decl.span) from None
    except (ArithmeticError, ValueError) as error:
        why = "the square root of a negative number, or a similar domain error" \
            if "domain" in str(error) else str(error)
        raise DrawError(f"{what} cannot be computed: {why}", decl.span) from None
    if not np.isfinite(value):
        raise DrawError(f"{what} is not a finite number", decl.span)
    return value


def _vertex_position(pieces: list[DrawnPiece], index: int, closed: bool, total: int) -> int:
    """Polyline index of declared vertex `index`."""
    if index == 0:
        return 0
    piece = pieces[index - 1]
    return (piece.first + piece.count) % total if closed else piece.first + piece.count
