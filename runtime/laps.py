"""A `Path` traced in time: filleted corners, constant cruise speed, ramps at open ends.

A polyline traced at constant speed has a velocity jump at every corner, which a PD
controller turns into a torque kick. So the lap replaces each corner by a circular fillet
of `corner_radius` (shrunk where the adjacent segments are short; the joints of a drawn arc
get the largest fillet that fits, so the arc is traced smoothly) and keeps the speed
constant along the traced curve; the fillet acceleration v^2/r is held under
`LapLimits.accel` by slowing the lap. With `corner_radius=0` the lap is the bare polyline
(speed exactly perimeter/period, velocity jumps at corners). Open paths (pick) go out and
back with a dwell at each end; each leg starts and stops with a smooth speed ramp so that
velocity stays continuous, and cruises at constant speed in between.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .paths import Path

__all__ = ["Lap", "LapLimits"]

# A fillet may use at most this share of each adjacent segment.
FILLET_SHARE = 0.5


@dataclass(frozen=True)
class LapLimits:
    """What a lap may ask of the arm (transitions add to these, see carttraj)."""

    speed: float = 0.20  # [m/s] cruise speed cap of a lap
    accel: float = 4.0  # [m/s^2] cap of fillet and ramp acceleration on a lap
    corner_radius: float = 0.01  # [m] fillet radius at corners
    ramp_time: float = 0.3  # [s] speed ramp at each end of an open path's leg


def _primitives(path: Path, radius: float) -> tuple[dict[str, np.ndarray], float]:
    """Lines and fillet arcs of the traced curve, as arrays, plus the smallest fillet radius."""
    segs = path.segments
    n = len(segs)
    inner = range(n) if path.closed else range(n - 1)  # corner i joins segs[i] and segs[i+1]
    cut = np.zeros((n, 2))  # [m] length removed at the start / end of each segment
    arcs: dict[int, tuple[np.ndarray, float, float, float, float]] = {}
    r_min = np.inf
    for i in inner:
        a, b = segs[i], segs[(i + 1) % n]
        perp = a.direction[0] * b.direction[1] - a.direction[1] * b.direction[0]
        turn = float(np.arctan2(perp, np.dot(a.direction, b.direction)))
        if radius <= 0.0 or abs(turn) < 1e-9:
            continue
        half = np.tan(abs(turn) / 2)
        # a joint inside a drawn curve is rounded as far as it may be: the fillets of
        # consecutive joints then meet, and trace the curve with its own curvature
        wanted = np.inf if path.smooth[(i + 1) % n] else radius
        r = min(wanted, FILLET_SHARE * min(a.length, b.length) / half)
        tangent_len = r * half
        cut[i, 1] = cut[(i + 1) % n, 0] = tangent_len
        sign = np.sign(turn)
        p1 = a.end - tangent_len * a.direction
        center = p1 + r * sign * np.array([-a.direction[1], a.direction[0]])
        phi0 = float(np.arctan2(*(p1 - center)[::-1]))
        arcs[i] = (center, r, phi0, float(sign), r * abs(turn))
        r_min = min(r_min, r)
    rows = []
    for i, seg in enumerate(segs):
        start = seg.start + cut[i, 0] * seg.direction
        rows.append((0, start, seg.direction, np.zeros(2), 1.0, 0.0, 1.0,
                     seg.length - cut[i].sum()))
        if i in arcs:
            c, r, phi0, sign, length = arcs[i]
            rows.append((1, start, seg.direction, c, r, phi0, sign, length))
    cols = list(zip(*rows, strict=True))
    prims = {name: np.array(col, dtype=float) for name, col in
             zip(("arc", "start", "dir", "center", "r", "phi0", "sign", "length"), cols,
                 strict=True)}
    prims["s0"] = np.concatenate([[0.0], np.cumsum(prims["length"])[:-1]])
    return prims, r_min


class Lap:
    """One family instance traced with a period; `state(tau)` gives p, v, a at lap time tau.

    `period` is the effective period: longer than `period_requested` (and `slowed` True) when
    the requested one would break `limits.speed` or `limits.accel`.
    """

    def __init__(self, path: Path, period: float, limits: LapLimits = LapLimits()) -> None:
        self.path, self.limits, self.period_requested = path, limits, float(period)
        self._p, r_min = _primitives(path, limits.corner_radius)
        self.length = float(self._p["length"].sum())  # [m] traced length, one way
        cap = limits.speed
        if np.any(self._p["arc"] > 0):
            cap = min(cap, float(np.sqrt(limits.accel * r_min)))
        if path.closed:
            self.speed = min(self.length / period, cap)  # [m/s]
            self.period = self.length / self.speed
            self.leg_time = self.dwell_time = self.ramp_time = 0.0
        else:
            f = path.dwell_fraction
            leg = period * (1 - 2 * f) / 2
            self.ramp_time = min(limits.ramp_time, leg / 3)
            cap = min(cap, limits.accel * self.ramp_time / 1.5)  # peak ramp accel 1.5 V/T_r
            self.speed = min(self.length / (leg - self.ramp_time), cap)
            self.leg_time = self.length / self.speed + self.ramp_time
            self.period = 2 * self.leg_time / (1 - 2 * f)
            self.dwell_time = f * self.period
        self.slowed = self.period > self.period_requested * (1 + 1e-9)

    def _ramp(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Arc length, speed, tangential accel along one leg at leg time u (open paths)."""
        v, tr, leg = self.speed, self.ramp_time, self.leg_time
        x0 = np.clip(u / tr, 0.0, 1.0)
        x1 = np.clip((leg - u) / tr, 0.0, 1.0)
        s = np.where(u < tr, v * tr * (x0**3 - x0**4 / 2),
                     np.where(u > leg - tr, self.length - v * tr * (x1**3 - x1**4 / 2),
                              v * tr / 2 + v * (u - tr)))
        sd = np.where(u < tr, v * (3 * x0**2 - 2 * x0**3),
                      np.where(u > leg - tr, v * (3 * x1**2 - 2 * x1**3), v))
        sdd = np.where(u < tr, v / tr * 6 * x0 * (1 - x0),
                       np.where(u > leg - tr, -v / tr * 6 * x1 * (1 - x1), 0.0))
        return s, sd, sdd

    def _timing(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Arc length, its rate and its second derivative at lap time tau."""
        tau = np.mod(tau, self.period)
        if self.path.closed:
            return np.mod(self.speed * tau, self.length), np.full_like(tau, self.speed), \
                np.zeros_like(tau)
        leg, dwell = self.leg_time, self.dwell_time
        back = tau - leg - dwell
        s_f, sd_f, sdd_f = self._ramp(np.clip(tau, 0.0, leg))
        s_b, sd_b, sdd_b = self._ramp(np.clip(back, 0.0, leg))
        out = tau < leg
        home = (back >= 0) & (back < leg)
        s = np.where(out, s_f, np.where(home, self.length - s_b,
                                        np.where(back < 0, self.length, 0.0)))
        sd = np.where(out, sd_f, np.where(home, -sd_b, 0.0))
        sdd = np.where(out, sdd_f, np.where(home, -sdd_b, 0.0))
        return s, sd, sdd

    def state(self, tau: float | np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position, velocity, acceleration at lap time tau; arrays of shape (..., 2)."""
        tau = np.asarray(tau, dtype=float)
        s, sd, sdd = self._timing(tau)
        pr = self._p
        i = np.clip(np.searchsorted(pr["s0"], s, side="right") - 1, 0, len(pr["s0"]) - 1)
        u = (s - pr["s0"][i])[..., None]
        phi = pr["phi0"][i][..., None] + pr["sign"][i][..., None] * u / pr["r"][i][..., None]
        radial = np.concatenate([np.cos(phi), np.sin(phi)], axis=-1)
        is_arc = (pr["arc"][i] > 0)[..., None]
        sign = pr["sign"][i][..., None]
        pos = np.where(is_arc, pr["center"][i] + pr["r"][i][..., None] * radial,
                       pr["start"][i] + pr["dir"][i] * u)
        tangent = np.where(is_arc, sign * np.stack([-radial[..., 1], radial[..., 0]], -1),
                           pr["dir"][i])
        curv = np.where(is_arc, -radial / pr["r"][i][..., None], 0.0)
        vel = tangent * sd[..., None]
        acc = tangent * sdd[..., None] + curv * (sd**2)[..., None]
        return pos, vel, acc

    def phase_near(self, point: np.ndarray, velocity: np.ndarray, *,
                   velocity_weight: float = 0.2) -> float:
        """Lap time whose state best matches (point, velocity); velocity_weight is in [s].

        Position dominates; the velocity term picks the right leg of an open path and the
        right side of a corner, which keeps the blend of a transition short.
        """
        n = int(max(2000, self.period / 0.005))
        tau = np.linspace(0.0, self.period, n, endpoint=False)
        p, v, _ = self.state(tau)
        cost = np.sum((p - point) ** 2, axis=-1) + velocity_weight**2 * np.sum(
            (v - velocity) ** 2, axis=-1)
        return float(tau[int(np.argmin(cost))])
