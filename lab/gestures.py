"""Gesture files: how an operator asks for each change, as data beside the rule files.

A rule folder may hold a `gestures.yaml` file and `*.gestures.yaml` files (a new shape's
own, say). Each gesture names the family it starts on,
what the operator wants (another family, or a parameter up or down), and the places where
the operator pushes: a vertex, or a stretch of a segment, of the path being traced (or of
another family drawn with the same parameters), each with a direction. The simulated
operator (`nudge.lab.performer`) performs a gesture in many ways; the perception benchmark
measures the rules against those performances. Nothing here knows any family by name: the
names are checked against the loaded rule files, and a bad name is an error that names the
file and the field.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path as FilePath
from typing import Literal

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from nudge.dsl.suggestions import suggest
from nudge.runtime.paths import FamilyCatalog, Path

GESTURE_FILE = "gestures.yaml"  # a folder's main gesture file, read first
GESTURE_GLOB = "*.gestures.yaml"  # then these, in name order (a new shape's own file)
RADIAL = {"out", "in"}
NORMAL = {"normal out", "normal in"}
MOTION = {"along", "against"}
FIXED = {"up": (0.0, 1.0), "down": (0.0, -1.0), "left": (-1.0, 0.0), "right": (1.0, 0.0)}
WORDS = RADIAL | NORMAL | MOTION | set(FIXED) | {"across"}


class GestureError(ValueError):
    """A gesture file that cannot be used; the message names the file and the field."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class PlaceSpec(_Strict):
    """Where one push goes, and which way."""

    at: str | None = Field(None, description="a vertex: NAME, or FAMILY.NAME")
    segment: str | tuple[str, str] | None = Field(
        None, description="a segment: NAME, or [FROM, TO] for two consecutive vertices")
    along: tuple[float, float] = Field((0.3, 0.7), description="stretch of the segment, 0..1")
    push: str | tuple[float, float] = Field(
        description="out, in, normal out, normal in, along, against, across, up, down, left, "
                    "right, toward [FAMILY.]VERTEX, or a vector [dx, dz]")

    @field_validator("along")
    @classmethod
    def _fractions(cls, value: tuple[float, float]) -> tuple[float, float]:
        if not 0.0 <= value[0] <= value[1] <= 1.0:
            raise ValueError("give [low, high] with 0 <= low <= high <= 1")
        return value

    @field_validator("push")
    @classmethod
    def _direction(cls, value: str | tuple[float, float]) -> str | tuple[float, float]:
        if isinstance(value, tuple):
            if not all(math.isfinite(v) for v in value) or math.hypot(*value) == 0.0:
                raise ValueError("a direction vector must be finite and not zero")
            return value
        if value not in WORDS and not value.startswith("toward "):
            raise ValueError(f"unknown direction '{value}'{suggest(value, WORDS)}; use one of "
                             f"{', '.join(sorted(WORDS))}, 'toward VERTEX' or [dx, dz]")
        return value


class Want(_Strict):
    """The operator's intent: a family, or parameters moved up or down (or both)."""

    model_config = ConfigDict(extra="allow", frozen=True)
    shape: str | None = None

    @property
    def moves(self) -> dict[str, int]:
        """{parameter: +1 up or -1 down}."""
        out = {}
        for name, value in (self.model_extra or {}).items():
            if value not in ("up", "down"):
                raise GestureError(f"want.{name}: say 'up' or 'down', got {value!r}")
            out[name] = 1 if value == "up" else -1
        return out


class GestureSpec(_Strict):
    name: str
    doc: str = ""
    start: str = Field(alias="from", description="family the path is on")
    want: Want
    order: Literal["any", "around"] = Field(
        "any", description="any: the places in a random order; around: from any place, in "
                           "the order listed (either way round)")
    places: tuple[PlaceSpec, ...] = Field(min_length=1)
    stress: bool = Field(False, description="a test that nothing else changes")
    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)


@dataclass(frozen=True)
class Gesture:
    """A checked gesture, with the file it came from."""

    spec: GestureSpec
    source: str

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def start(self) -> str:
        return self.spec.start

    @property
    def target_shape(self) -> str:
        return self.spec.want.shape or self.spec.start

    @property
    def moves(self) -> dict[str, int]:
        return self.spec.want.moves

    @property
    def kind(self) -> str:
        return "shape" if self.spec.want.shape else "parameter"


def load_gestures(folder: FilePath, catalog: FamilyCatalog) -> list[Gesture]:
    """Every gesture of the folder's gesture files, checked against the catalogue."""
    gestures: list[Gesture] = []
    for path in gesture_files(FilePath(folder)):
        gestures.extend(parse_gestures(path.read_text(encoding="utf-8"), str(path), catalog))
    names = [g.name for g in gestures]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise GestureError(f"{folder}: gesture names used twice: {', '.join(twice)}")
    return gestures


def gesture_files(folder: FilePath) -> list[FilePath]:
    main = folder / GESTURE_FILE
    return ([main] if main.is_file() else []) + sorted(folder.glob(GESTURE_GLOB))


def parse_gestures(text: str, source: str, catalog: FamilyCatalog) -> list[Gesture]:
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise GestureError(f"{source}: not valid YAML: {error}") from None
    if not isinstance(data, dict) or not isinstance(data.get("gestures"), list):
        raise GestureError(f"{source}: a gesture file is a mapping with a 'gestures' list")
    out = []
    for index, item in enumerate(data["gestures"]):
        try:
            spec = GestureSpec.model_validate(item)
        except ValidationError as error:
            errors = error.errors()
            if len(errors) > 1:  # a bad place also empties `places`: say the first thing
                errors = [e for e in errors if e["loc"] != ("places",)] or errors
            name = item.get("name") if isinstance(item, dict) else None
            problems = "; ".join(
                f"gestures.{index}.{'.'.join(str(p) for p in e['loc'])}: "
                f"{e['msg'].removeprefix('Value error, ')}" for e in errors)
            raise GestureError(f"{source}: {problems}"
                               + (f" (gesture '{name}')" if name else "")) from None
        gesture = Gesture(spec, source)
        _check_names(gesture, index, catalog)
        out.append(gesture)
    return out


def _check_names(gesture: Gesture, index: int, catalog: FamilyCatalog) -> None:
    where = f"{gesture.source}: gestures.{index}"
    spec = gesture.spec
    families = catalog.names()
    for field, name in (("from", spec.start), ("want.shape", spec.want.shape)):
        if name is not None and name not in families:
            raise GestureError(f"{where}.{field}: unknown family '{name}'"
                               f"{suggest(name, families)}")
    try:
        moves = spec.want.moves
    except GestureError as error:
        raise GestureError(f"{where}.{error}") from None
    for name in moves:
        if name not in catalog.parameters:
            raise GestureError(f"{where}.want.{name}: no such parameter"
                               f"{suggest(name, catalog.parameters)}")
    params = catalog.defaults()
    for k, place in enumerate(spec.places):
        try:
            PlacePlanner(catalog, spec.start).resolve(place, params, np.random.default_rng(0))
        except GestureError as error:
            raise GestureError(f"{where}.places.{k}.{error} (gesture '{spec.name}')") from None


@dataclass(frozen=True)
class Aim:
    """A resolved push: the path point to push at, and the unit direction (or a word the
    operator resolves as it pushes: `along` and `against` follow the tool's motion)."""

    point: tuple[float, float]
    direction: tuple[float, float] | None
    motion: int = 0  # +1 along the motion, -1 against, 0 a fixed direction
    tangent: tuple[float, float] = (1.0, 0.0)  # the path's direction there (with `motion`)


class PlacePlanner:
    """Turns a place into a point and a direction on the path as it is drawn now."""

    def __init__(self, catalog: FamilyCatalog, family: str) -> None:
        self.catalog = catalog
        self.family = family

    def resolve(self, place: PlaceSpec, params: Mapping[str, float],
                rng: np.random.Generator) -> Aim:
        path = self._path(self.family, params)
        if (place.at is None) == (place.segment is None):
            raise GestureError("at: give exactly one of 'at' (a vertex) or 'segment'")
        if place.at is not None:
            point = self._vertex(place.at, params, "at")
        else:
            point = self._on_segment(path, place, rng)
        return self._aim(point, place.push, path, params, rng)

    def _path(self, family: str, params: Mapping[str, float]) -> Path:
        clamped, _ = self.catalog.clamp(family, params)
        return self.catalog.path(family, clamped)

    def _vertex(self, name: str, params: Mapping[str, float], field: str) -> np.ndarray:
        family, _, vertex = name.rpartition(".")
        family = family or self.family
        if family not in self.catalog.names():
            raise GestureError(f"{field}: unknown family '{family}'"
                               f"{suggest(family, self.catalog.names())}")
        fam = self.catalog.get(family)
        names = [v.name for v in fam.vertices]
        if vertex not in names:
            raise GestureError(f"{field}: family '{family}' has no vertex '{vertex}'"
                               f"{suggest(vertex, names)} (it has: {', '.join(names)})")
        clamped, _ = self.catalog.clamp(family, params)
        v = fam.vertices[names.index(vertex)]
        return np.array([float(v.x(clamped, None)), float(v.z(clamped, None))])

    def _on_segment(self, path: Path, place: PlaceSpec, rng: np.random.Generator
                    ) -> np.ndarray:
        fam = self.catalog.get(self.family)
        names = [v.name for v in fam.vertices]
        if isinstance(place.segment, str):
            name = place.segment
            index = next((i for i, p in enumerate(fam.pieces) if p.name == name), None)
            if index is None:
                raise GestureError(f"segment: family '{self.family}' has no segment '{name}'"
                                   f"{suggest(name, fam.segment_names)} (it has: "
                                   f"{', '.join(fam.segment_names) or 'none named'})")
        else:
            a, b = place.segment
            for end in (a, b):
                if end not in names:
                    raise GestureError(f"segment: family '{self.family}' has no vertex '{end}'"
                                       f"{suggest(end, names)}")
            i, j = names.index(a), names.index(b)
            n = len(names)
            if j == (i + 1) % n and (fam.closed or j > i):
                index = i
            elif i == (j + 1) % n and (fam.closed or i > j):
                index = j
            else:
                raise GestureError(f"segment: '{a}' and '{b}' are not next to each other")
        piece = path.pieces[index]
        fraction = float(rng.uniform(*place.along))
        return _point_along(path, piece.first, piece.count, fraction * piece.length)

    def _aim(self, point: np.ndarray, push: str | tuple[float, float], path: Path,
             params: Mapping[str, float], rng: np.random.Generator) -> Aim:
        p = (float(point[0]), float(point[1]))
        if isinstance(push, tuple):
            return Aim(p, _unit(np.array(push, float)))
        if push in MOTION:  # which way along the path: the tool's motion as it comes by
            tangent = path.tangent_at_point(point)
            return Aim(p, None, 1 if push == "along" else -1,
                       (float(tangent[0]), float(tangent[1])))
        if push in FIXED:
            return Aim(p, FIXED[push])
        radial = point - path.center
        if push in RADIAL or push == "across":
            if math.hypot(*radial) < 1e-9:
                raise GestureError("push: the point is the path's centre: no radial direction")
            out = _unit(radial)
            if push == "across":
                sign = 1.0 if rng.random() < 0.5 else -1.0
                return Aim(p, (-sign * out[1], sign * out[0]))
            return Aim(p, out if push == "out" else (-out[0], -out[1]))
        if push in NORMAL:
            normal = path.outward_normal(point)
            sign = 1.0 if push == "normal out" else -1.0
            return Aim(p, (sign * float(normal[0]), sign * float(normal[1])))
        target = self._vertex(push.removeprefix("toward ").strip(), params, "push")
        if math.hypot(*(target - point)) < 1e-9:
            raise GestureError("push: the point is the vertex it pushes toward")
        return Aim(p, _unit(target - point))


def _unit(v: np.ndarray) -> tuple[float, float]:
    n = math.hypot(float(v[0]), float(v[1]))
    return float(v[0]) / n, float(v[1]) / n


def _point_along(path: Path, first: int, count: int, distance: float) -> np.ndarray:
    """The point `distance` [m] along edges first .. first + count - 1."""
    for k in range(first, first + count):
        seg = path.segments[k]
        if distance <= seg.length or k == first + count - 1:
            u = min(max(distance / seg.length, 0.0), 1.0) if seg.length else 0.0
            return seg.start + u * (seg.end - seg.start)
        distance -= seg.length
    raise AssertionError("unreachable")
