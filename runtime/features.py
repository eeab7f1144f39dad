"""The impulse features the fuzzy rule files name (table in `nudge.runtime.preprocessing`).

Two kinds. `FEATURE_NAMES` are the preprocessing contract: properties of the force, the
direction of travel and the current path that need no family's names (`velocity_angle`,
`side_kind`, ...), computed here. Every other geometric feature is declared in the rule
files with a definition (`feature side = nearest segment of rectangle`), and
`GeometricFeatures` evaluates those definitions on the families drawn with the current
parameters about the current path's centre. Pure functions of the application point, the
mean force, the direction of travel, the current `Path` and the previous impulse.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from functools import cache
from typing import TYPE_CHECKING

import numpy as np

from nudge.dsl import Feature
from nudge.dsl.units import ANGLE

from .geometry import line_angle_deg, signed_angle_deg
from .paths import RuleRuntimeError

if TYPE_CHECKING:
    from .impulses import Impulse
    from .paths import FamilyCatalog, Path

__all__ = [
    "ANGLE_FEATURE_NAMES",
    "FEATURE_NAMES",
    "GeometricFeatures",
    "NO_PREVIOUS_S",
    "compute_features",
    "force_axis",
    "in_si",
    "rule_inputs",
    "shipped_geometry",
]

FEATURE_NAMES = (
    "velocity_angle", "radial_angle", "vertical_angle", "magnitude", "duration", "side_kind",
    "axis_change", "since_previous", "force_axis", "velocity_skew", "axis_angle",
)
# Computed in degrees for people and tests; `in_si` gives the rule files their SI radians.
ANGLE_FEATURE_NAMES = ("velocity_angle", "radial_angle", "vertical_angle", "velocity_skew",
                       "axis_angle")
NO_PREVIOUS_S = 1e3  # [s] since_previous when there is no previous impulse
CENTER_RADIUS = 0.1  # share of the path's size within which radial_angle uses the normal
_UP = np.array([0.0, 1.0])


def in_si(features: dict[str, float | str], angles: tuple[str, ...] | None = None
          ) -> dict[str, float | str]:
    """The same features with angles in radians, as every rule file and evaluator expects.

    `angles`: which features are angles (default: the contract's and the shipped rule
    files' computed ones)."""
    if angles is None:
        angles = ANGLE_FEATURE_NAMES + shipped_geometry().angles
    out = dict(features)
    for name in angles:
        value = out.get(name)
        if isinstance(value, float):
            out[name] = float(np.radians(value))
    return out


def rule_inputs():
    """What the runtime writes for rules to read besides the rule files' own features:
    preprocessing's contract and the voting machinery's runner-up (for `nudge check`)."""
    from nudge.dsl import Provided

    from .keys import RUNNER_UP_CONFIDENCE

    return Provided(preprocessing=FEATURE_NAMES, blackboard=(RUNNER_UP_CONFIDENCE,))


def force_axis(force: np.ndarray | tuple[float, float]) -> str:
    """Dominant axis of a force: "horizontal" if |fx| >= |fz| else "vertical"."""
    return "horizontal" if abs(force[0]) >= abs(force[1]) else "vertical"


def _skew_deg(angle: float) -> float:
    """Distance in degrees from `angle` to the nearest multiple of 90, in [0, 45]."""
    r = angle % 90.0
    return min(r, 90.0 - r)


class GeometricFeatures:
    """Evaluates a program's computed features (`feature x = ...`) for one impulse.

    Families are drawn with the current path's parameters about its centre (cached by the
    catalogue). Angles come out in degrees, like the contract's. A definition that cannot be
    evaluated here (a division by zero, say) gives a missing value, which fires no rule.
    """

    def __init__(self, features: Mapping[str, Feature], catalog: FamilyCatalog) -> None:
        self.catalog = catalog
        computed = [f for f in features.values() if f.definition is not None]
        # `X against previous` reads X's value for this impulse: those come last
        computed.sort(key=lambda f: f.previous_of is not None)
        self.features = {f.name: f for f in computed}
        self.angles = tuple(n for n, f in self.features.items() if f.dimension == ANGLE)
        # the family whose corner or segment names X's value is one of
        self._family_of = {f.previous_of: self.features[f.previous_of].decl.definition
                           .target.text for f in computed if f.previous_of is not None
                           and f.decl.definition.primitive == "against_previous"}

    def compute(self, point: np.ndarray, force: np.ndarray, path: Path,
                previous: Mapping[str, float | str] | None) -> dict[str, float | str | None]:
        values: dict[str, float | str | None] = {}
        drawn: dict[str | None, Path] = {None: path}

        def family_path(name: str | None) -> Path:
            if name not in drawn:  # with that family's own limits (the cross's thickness)
                params, _ = self.catalog.clamp(name, path.params)
                drawn[name] = self.catalog.path(name, params, center=path.center)
            return drawn[name]

        def geometry(key: tuple) -> float | str:
            primitive, target, segment, feature = key
            if primitive == "previous_value":  # that feature's value at the previous impulse
                return previous.get(feature) if previous is not None else None
            if primitive == "against_previous":
                return self._relation(feature, values.get(feature), previous,
                                      family_path(self._family_of[feature]))
            on = family_path(target)
            if primitive == "distance_corner":
                return on.corner_distance(point)
            if primitive == "distance_path":
                return on.distance(point)
            if primitive == "length_nearest":
                return on.nearest_piece(point).length
            if primitive == "angle_normal":
                return signed_angle_deg(on.outward_normal(point), force)
            if primitive == "nearest_corner":
                return on.corner_names[on.nearest_corner(point)]
            if primitive == "nearest_segment":
                return on.nearest_named_piece(point).name
            piece = next(p for p in on.pieces if p.name == segment)
            distance, edge = on.piece_distance(piece, point)
            if primitive == "distance_segment":
                return distance
            return line_angle_deg(edge.direction, force)  # angle_segment

        for name, feature in self.features.items():
            try:
                value = feature.definition(path.params, geometry)
            except (ArithmeticError, ValueError, KeyError, RuleRuntimeError):
                value = None  # a family that cannot be drawn here: the rules that read it rest
            if isinstance(value, float) and not math.isfinite(value):
                # a distance to nothing (a family without corners): as far as the domain goes
                value = feature.domain[1] if value > 0 and feature.domain else None
            values[name] = value
        return values

    @staticmethod
    def _relation(feature: str, now, previous, on: Path) -> str:
        """none, same, opposite (antiparallel segments, or corners across the centre),
        adjacent (segments that share a vertex, consecutive corners) or apart."""
        before = previous.get(feature) if previous is not None else None
        if not isinstance(before, str) or not isinstance(now, str):
            return "none"
        if before == now:
            return "same"
        if now in on.corner_names and before in on.corner_names:
            a, b = on.corner_names.index(now), on.corner_names.index(before)
            pa, pb = on.corners[a] - on.center, on.corners[b] - on.center
            if np.allclose(pa, -pb, atol=1e-9):
                return "opposite"
            k = len(on.corner_names)
            steps = (1, k - 1) if on.closed else (1,)  # an open path's ends do not meet
            return "adjacent" if abs(a - b) in steps else "apart"
        names = [p.name for p in on.pieces]
        if now not in names or before not in names:
            return "none"
        a, b = on.pieces[names.index(now)], on.pieces[names.index(before)]
        da = on.segments[a.first].direction
        db = on.segments[b.first].direction
        if not (a.arc or b.arc) and float(np.dot(da, db)) < -1 + 1e-9:
            return "opposite"
        n = len(on.pieces)
        touching = abs(names.index(now) - names.index(before)) in (1, n - 1 if on.closed else 1)
        return "adjacent" if touching else "apart"


@cache
def shipped_geometry() -> GeometricFeatures:
    """The computed features of the shipped rule files."""
    from .paths import shipped_catalog

    catalog = shipped_catalog()
    return GeometricFeatures(catalog.program.features, catalog)


def compute_features(point: np.ndarray, force: np.ndarray, direction: np.ndarray,
                     path: Path, *, duration: float, t_start: float,
                     previous: Impulse | None,
                     geometric: GeometricFeatures | None = None) -> dict[str, float | str]:
    """FEATURE_NAMES and the rule files' computed features for one impulse.

    `previous` is None when there is no previous impulse within the memory window;
    `geometric` defaults to the shipped rule files' computed features.
    """
    rel = point - path.center
    # near the centre (the middle of the triangle's hypotenuse, say) point - centre has no
    # stable direction; the path's own outward normal stands in for it there
    near_center = np.hypot(*rel) < CENTER_RADIUS * path.scale
    outward = path.outward_normal(point) if near_center else rel
    if previous is None:
        axis_change = "none"
    else:
        same = force_axis(force) == force_axis(previous.mean_force)
        axis_change = "same" if same else "alternate"
    velocity_angle = signed_angle_deg(direction, force)
    features: dict[str, float | str] = {
        "velocity_angle": velocity_angle,
        "radial_angle": signed_angle_deg(outward, force),
        "vertical_angle": signed_angle_deg(_UP, force),
        "magnitude": float(np.hypot(*force)),
        "duration": float(duration),
        "side_kind": path.segment_kind(point).value,
        "axis_change": axis_change,
        "since_previous": (t_start - previous.t_end) if previous is not None else NO_PREVIOUS_S,
        "force_axis": force_axis(force),
        "velocity_skew": _skew_deg(velocity_angle),
        "axis_angle": _skew_deg(signed_angle_deg(_UP, force)),
    }
    geometric = geometric if geometric is not None else shipped_geometry()
    computed = geometric.compute(point, force, path,
                                 previous.features if previous is not None else None)
    features.update(computed)  # type: ignore[arg-type]
    return features
