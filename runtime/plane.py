"""The path plane in the robot's world: where the trajectories are drawn.

Paths, the reference and the perception's features live in path coordinates (x, z) [m]:
x to the operator's right, z up, from the plane's origin. A robot gives positions, velocities
and forces in its own world frame; `PlaneFrame` converts between the two. The default is the
simulated PUMA's plane (a vertical plane 0.5 m in front of its base, 0.65 m up), which a real
installation replaces with its own.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class PlaneFrame:
    """origin [m] and the plane's x and z axes (unit, orthogonal), in world coordinates."""

    origin: Vec3 = (0.50, 0.0, 0.65)
    x_axis: Vec3 = (0.0, 1.0, 0.0)  # the operator's right
    z_axis: Vec3 = (0.0, 0.0, 1.0)  # up

    def __post_init__(self) -> None:
        for name in ("origin", "x_axis", "z_axis"):
            value = tuple(float(c) for c in getattr(self, name))
            if len(value) != 3 or not all(math.isfinite(c) for c in value):
                raise ValueError(f"{name} must be three finite numbers, got {value!r}")
            object.__setattr__(self, name, value)
        for name in ("x_axis", "z_axis"):
            if abs(math.hypot(*getattr(self, name)) - 1.0) > 1e-9:
                raise ValueError(f"{name} must be a unit vector, got {getattr(self, name)}")
        if abs(sum(a * b for a, b in zip(self.x_axis, self.z_axis, strict=True))) > 1e-9:
            raise ValueError("x_axis and z_axis must be orthogonal")

    @property
    def normal(self) -> Vec3:
        """x cross z: out of the plane, toward the operator for the default frame."""
        (a, b, c), (d, e, f) = self.x_axis, self.z_axis
        return b * f - c * e, c * d - a * f, a * e - b * d

    def vector_to_plane(self, v: Vec3) -> tuple[float, float]:
        """A world vector's in-plane components (a velocity, a force)."""
        x, z = self.x_axis, self.z_axis
        return (v[0] * x[0] + v[1] * x[1] + v[2] * x[2], v[0] * z[0] + v[1] * z[1] + v[2] * z[2])

    def point_to_plane(self, p: Vec3) -> tuple[float, float]:
        o = self.origin
        return self.vector_to_plane((p[0] - o[0], p[1] - o[1], p[2] - o[2]))

    def vector_to_world(self, v: tuple[float, float]) -> Vec3:
        x, z = self.x_axis, self.z_axis
        return (v[0] * x[0] + v[1] * z[0], v[0] * x[1] + v[1] * z[1], v[0] * x[2] + v[1] * z[2])

    def point_to_world(self, p: tuple[float, float]) -> Vec3:
        v, o = self.vector_to_world(p), self.origin
        return o[0] + v[0], o[1] + v[1], o[2] + v[2]


DEFAULT_FRAME = PlaneFrame()
