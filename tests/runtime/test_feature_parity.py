"""The rule files' computed features reproduce the old hard-coded Python ones exactly.

The geometric features (corner and box-corner distances, the hypotenuse's distance and
angle, quadrant, side, previous side, normal angle) used to be Python that named the
rectangle's and the triangle's corners; they are now definitions in rules/features.nudge.
On a few thousand random impulses over the four paper families, random sizes, centres,
points, forces and previous impulses, every feature must come out as it did. The one
deliberate change since: corner distances are now divided by a corner's reach (3 cm, or 0.3
of the old scale on a small path) instead of the old scale, so they are compared in metres.
"""

from __future__ import annotations

import sys
from pathlib import Path as FilePath
from types import SimpleNamespace

import numpy as np
import pytest

from nudge.runtime.features import compute_features
from nudge.runtime.paths import Path, shipped_catalog

sys.path.insert(0, str(FilePath(__file__).resolve().parents[1]))
from reference import legacy_features  # noqa: E402

FAMILIES = ("rectangle", "triangle", "cross", "pick")
# feature -> the old scale it was divided by [m]
OLD_SCALE = {"corner_distance": lambda path, point: min(path.scale,
                                                        path.nearest_segment(point).length),
             "box_corner_distance": lambda path, point: path.scale}


def reach(scale: float) -> float:
    """The rule files' corner reach for a path of this scale [m]."""
    return min(0.03, 0.3 * scale)
N = 2400


def random_case(rng: np.random.Generator):
    family = FAMILIES[rng.integers(len(FAMILIES))]
    params = {"width": rng.uniform(0.10, 0.40), "height": rng.uniform(0.08, 0.30),
              "thickness": rng.uniform(0.02, 0.15)}
    center = rng.uniform(-0.05, 0.05, 2)
    path = Path.from_family(family, params, center=center)
    on = path.point_at(rng.uniform(0, path.length))
    point = on + rng.normal(0, 0.015, 2)
    angle = rng.uniform(-np.pi, np.pi)
    force = rng.uniform(3, 40) * np.array([np.cos(angle), np.sin(angle)])
    direction = path.tangent_at_point(point) * (1 if path.closed else rng.choice([-1, 1]))
    return path, point, force, direction


def tied(path: Path, point, side: str, other: str) -> bool:
    rectangle = shipped_catalog().path("rectangle", path.params, center=path.center)
    pieces = {p.name: p for p in rectangle.pieces}
    a = rectangle.piece_distance(pieces[side], point)[0]
    b = rectangle.piece_distance(pieces[other], point)[0]
    return abs(a - b) <= 1e-12


@pytest.mark.parametrize("seed", range(3))
def test_computed_features_equal_the_old_python_on_random_impulses(seed):
    rng = np.random.default_rng(seed)
    previous_old = previous_new = None
    compared = ties = 0
    for _ in range(N // 3):
        path, point, force, direction = random_case(rng)
        kwargs = {"duration": 0.3, "t_start": 10.0}
        old = legacy_features.compute_features(point, force, direction,
                                               legacy_features.legacy_path(path),
                                               previous=previous_old, **kwargs)
        new = compute_features(point, force, direction, path, previous=previous_new, **kwargs)
        side_tied = False
        for name, value in old.items():
            got = new[name]
            if name in OLD_SCALE:
                scale = OLD_SCALE[name](path, point)
                value = value * scale / reach(scale)
            if name == "previous_side" and side_tied:
                continue  # read off the tied side: compared from the next impulse on
            if name == "side" and got != value:
                # beyond a corner a point is as near to both of its sides: the old code's
                # choice was the rounding's, the new one is the side the family names first
                assert tied(path, point, got, value), (path, point, got, value)
                new = {**new, "side": value}  # so the next previous_side compares alike
                ties += 1
                side_tied = True
            elif isinstance(value, str):
                assert got == value, (name, path, point, force)
            else:
                assert got == pytest.approx(value, rel=1e-12, abs=1e-9), (name, path, point)
            compared += 1
        keep = rng.random() < 0.7  # the next impulse has a previous one, or none
        previous_old = SimpleNamespace(features=old, mean_force=force, t_end=9.0) if keep \
            else None
        previous_new = SimpleNamespace(features=new, mean_force=force, t_end=9.0) if keep \
            else None
    assert compared >= N // 3 * 18
    assert ties < N // 30  # ties are a corner's exterior, not the rule
