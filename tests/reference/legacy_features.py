"""The impulse features as the project computed them before families moved into rule files.

A frozen copy of the old Python (with its shape names hard-coded), kept only as the reference
that the rule files' computed features must reproduce (tests/runtime/test_feature_parity.py)
and as the "before" of benches/bench_preprocessing.py. Not used by the package.
"""

from __future__ import annotations

import numpy as np

from nudge.runtime.geometry import line_angle_deg, signed_angle_deg

from .legacy_paths import Path, Segment

FEATURE_NAMES = (
    "velocity_angle", "radial_angle", "vertical_angle", "magnitude", "duration",
    "corner_distance", "box_corner_distance", "hypotenuse_distance", "hypotenuse_angle",
    "quadrant", "side", "side_kind", "previous_side", "axis_change", "since_previous",
)
EXTRA_FEATURE_NAMES = ("force_axis", "velocity_skew", "axis_angle", "normal_angle")
# Computed in degrees for people and tests; `in_si` gives the rule files their SI radians.
ANGLE_FEATURE_NAMES = ("velocity_angle", "radial_angle", "vertical_angle", "hypotenuse_angle",
                       "velocity_skew", "axis_angle", "normal_angle")
QUADRANTS = ("upper_left", "upper_right", "lower_left", "lower_right")
SIDES = ("top", "bottom", "left", "right")
SIDE_KINDS = ("horizontal", "vertical", "diagonal")
SIDE_RELATIONS = ("none", "same", "opposite", "adjacent")
AXIS_CHANGES = ("none", "same", "alternate")
NO_PREVIOUS_S = 1e3  # [s] since_previous when there is no previous impulse
CENTER_RADIUS = 0.1  # share of min(w, h) within which radial_angle uses the path normal
_OPPOSITE = {"top": "bottom", "bottom": "top", "left": "right", "right": "left"}
_UP = np.array([0.0, 1.0])


def _box(path: Path) -> tuple[np.ndarray, dict[str, Segment], Segment, float]:
    """Would-be rectangle corners, its sides, the would-be hypotenuse, and min(w, h)."""
    c, w, h = path.center, path.params.width / 2, path.params.height / 2
    ll, lr, ur, ul = (c + np.array(v) for v in ((-w, -h), (w, -h), (w, h), (-w, h)))
    sides = {"top": Segment(ur, ul), "bottom": Segment(ll, lr), "left": Segment(ul, ll),
             "right": Segment(lr, ur)}
    return np.array([ll, lr, ur, ul]), sides, Segment(ul, lr), 2 * min(w, h)


def in_si(features: dict[str, float | str]) -> dict[str, float | str]:
    """The same features with angles in radians, as every rule file and evaluator expects."""
    out = dict(features)
    for name in ANGLE_FEATURE_NAMES:
        if name in out:
            out[name] = float(np.radians(out[name]))
    return out


def force_axis(force: np.ndarray | tuple[float, float]) -> str:
    """Dominant axis of a force: "horizontal" if |fx| >= |fz| else "vertical"."""
    return "horizontal" if abs(force[0]) >= abs(force[1]) else "vertical"


def _skew_deg(angle: float) -> float:
    """Distance in degrees from `angle` to the nearest multiple of 90, in [0, 45]."""
    r = angle % 90.0
    return min(r, 90.0 - r)


def side_relation(side: str, previous: str | None) -> str:
    """"none", "same", "opposite" or "adjacent" relation of two rectangle sides."""
    if previous is None:
        return "none"
    if side == previous:
        return "same"
    return "opposite" if _OPPOSITE[side] == previous else "adjacent"


def legacy_path(path) -> Path:
    """The old `Path` through the same corners as a new one (all of whose vertices are
    corners: the paper's four families)."""
    return Path(path.vertices, closed=path.closed, family=path.family, params=path.params,
                center=path.center, dwell_fraction=path.dwell_fraction)


def compute_features(point: np.ndarray, force: np.ndarray, direction: np.ndarray,
                     path: Path, *, duration: float, t_start: float,
                     previous) -> dict[str, float | str]:
    """FEATURE_NAMES and EXTRA_FEATURE_NAMES for one impulse.

    `previous` is None when there is no previous impulse within the memory window.
    """
    corners, sides, hyp, scale = _box(path)
    rel = point - path.center
    # near the centre (the middle of the triangle's hypotenuse) point - centre has no stable
    # direction; the path's own outward normal stands in for it there
    near_center = np.hypot(*rel) < CENTER_RADIUS * scale
    outward = path.outward_normal(point) if near_center else rel
    quadrant = ("upper" if rel[1] >= 0 else "lower") + "_" + ("right" if rel[0] >= 0
                                                              else "left")
    side = min(SIDES, key=lambda name: sides[name].distance(point))
    prev_side = previous.features["side"] if previous is not None else None
    if previous is None:
        axis_change = "none"
    else:
        same = force_axis(force) == force_axis(previous.mean_force)
        axis_change = "same" if same else "alternate"
    velocity_angle = signed_angle_deg(direction, force)
    return {
        "velocity_angle": velocity_angle,
        "radial_angle": signed_angle_deg(outward, force),
        "vertical_angle": signed_angle_deg(_UP, force),
        "magnitude": float(np.hypot(*force)),
        "duration": float(duration),
        # over the shorter of min(w, h) and the segment's own length: the cross's short arm
        # edges have a middle too, not only corners
        "corner_distance": path.corner_distance(point) / min(
            scale, path.nearest_segment(point).length),
        "box_corner_distance": float(np.min(np.linalg.norm(corners - point, axis=1))) / scale,
        "hypotenuse_distance": hyp.distance(point) / scale,
        "hypotenuse_angle": line_angle_deg(hyp.direction, force),
        "quadrant": quadrant,
        "side": side,
        "side_kind": path.segment_kind(point).value,
        "previous_side": side_relation(side, prev_side if isinstance(prev_side, str) else None),
        "axis_change": axis_change,
        "since_previous": (t_start - previous.t_end) if previous is not None else NO_PREVIOUS_S,
        # the extras read by the shipped rules
        "force_axis": force_axis(force),
        "velocity_skew": _skew_deg(velocity_angle),
        "axis_angle": _skew_deg(signed_angle_deg(_UP, force)),
        "normal_angle": signed_angle_deg(path.outward_normal(point), force),
    }
