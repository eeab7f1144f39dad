"""Plane geometry a family declaration needs: arcs through two vertices, crossings, orientation.

Pure numpy on (x, z) points in metres. The checker uses it to find bad geometry before a run,
and the runtime draws families with it, so both see the same curve.
"""

from __future__ import annotations

import math

import numpy as np

ARC_STEP = 2 * math.pi / 96  # [rad] of an arc's parameter per drawn piece
TINY = 1e-9  # [m] a length below this is zero


class ArcError(ValueError):
    """An arc that no axis-aligned ellipse about its centre draws the shorter way."""


def arc_points(start: np.ndarray, end: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """Points after `start` up to and including `end` on the axis-aligned ellipse about
    `centre` through both, the shorter way round (less than half a turn).

    The ellipse's two radii are what the two points determine; points placed symmetrically
    about an axis through the centre leave them open, and that is an error.
    """
    a, b = start - centre, end - centre
    det = a[0] ** 2 * b[1] ** 2 - a[1] ** 2 * b[0] ** 2
    scale = max(float(np.dot(a, a)), float(np.dot(b, b)), TINY)
    if abs(det) < 1e-9 * scale**2:
        raise ArcError("its two ends sit symmetrically about the centre, which leaves the "
                       "ellipse open; add a point between them")
    inv_rx2 = (b[1] ** 2 - a[1] ** 2) / det
    inv_rz2 = (a[0] ** 2 - b[0] ** 2) / det
    if inv_rx2 <= 0 or inv_rz2 <= 0:
        raise ArcError("no ellipse about the centre passes through both ends")
    rx, rz = 1 / math.sqrt(inv_rx2), 1 / math.sqrt(inv_rz2)
    t0 = math.atan2(a[1] / rz, a[0] / rx)
    sweep = (math.atan2(b[1] / rz, b[0] / rx) - t0 + math.pi) % (2 * math.pi) - math.pi
    if abs(sweep) > math.pi - 1e-6:
        raise ArcError("it turns half a turn, so its direction is open; add a point between "
                       "its ends")
    steps = max(1, math.ceil(abs(sweep) / ARC_STEP - 1e-9))
    t = t0 + sweep * np.arange(1, steps + 1) / steps
    points = centre + np.stack([rx * np.cos(t), rz * np.sin(t)], axis=-1)
    points[-1] = end  # exactly the declared vertex
    return points


def signed_area(points: np.ndarray) -> float:
    """Shoelace area of a closed polygon: positive when counter-clockwise."""
    x, z = points[:, 0], points[:, 1]
    return 0.5 * float(np.dot(x, np.roll(z, -1)) - np.dot(z, np.roll(x, -1)))


def first_crossing(points: np.ndarray, closed: bool) -> tuple[int, int] | None:
    """The first pair of non-adjacent edges (i, j) that touch or cross, if any.

    Edge i runs from points[i] to points[i + 1] (wrapping when closed).
    """
    ends = np.roll(points, -1, axis=0) if closed else points[1:]
    starts = points if closed else points[:-1]
    n = len(starts)
    if n < 3:
        return None
    p, r = starts[:, None, :], (ends - starts)[:, None, :]
    q, s = starts[None, :, :], (ends - starts)[None, :, :]

    def cross(u, v):
        return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]

    denom = cross(r, s)
    qp = q - p
    with np.errstate(divide="ignore", invalid="ignore"):
        t = cross(qp, s) / denom
        u = cross(qp, r) / denom
    eps = 1e-9
    hits = (np.abs(denom) > 1e-15) & (t >= -eps) & (t <= 1 + eps) & (u >= -eps) & (u <= 1 + eps)
    # collinear overlapping edges
    collinear = (np.abs(denom) <= 1e-15) & (np.abs(cross(qp, r)) <= 1e-15)
    if collinear.any():
        rr = np.maximum(np.sum(r * r, axis=-1), 1e-30)
        t0 = np.sum(qp * r, axis=-1) / rr
        t1 = t0 + np.sum(s * r, axis=-1) / rr
        overlap = (np.minimum(t0, t1) < 1 - eps) & (np.maximum(t0, t1) > eps)
        hits |= collinear & overlap
    i, j = np.triu_indices(n, k=2)
    keep = ~((i == 0) & (j == n - 1)) if closed else np.ones(len(i), dtype=bool)
    i, j = i[keep], j[keep]
    bad = np.nonzero(hits[i, j])[0]
    return (int(i[bad[0]]), int(j[bad[0]])) if len(bad) else None
