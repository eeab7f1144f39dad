"""One instant of a `Lap` in plain floats: the 1 kHz reference's fast path.

`Lap.state` is written for arrays (planning, plotting, checks); called at every servo tick on
one time it costs tens of microseconds in numpy's per-call overhead. This evaluates the same
formulas for a single time with Python floats and `math`, which is what carttraj calls at
1 kHz. Tests hold the two to the same values.
"""

from __future__ import annotations

import math
from bisect import bisect_right

Vec = tuple[float, float]


class LapPoint:
    def __init__(self, lap) -> None:
        p = lap._p
        self.lap = lap
        self.s0 = p["s0"].tolist()
        self.arc = p["arc"].tolist()
        self.start = [tuple(row) for row in p["start"].tolist()]
        self.dir = [tuple(row) for row in p["dir"].tolist()]
        self.center = [tuple(row) for row in p["center"].tolist()]
        self.r = p["r"].tolist()
        self.phi0 = p["phi0"].tolist()
        self.sign = p["sign"].tolist()

    def _ramp(self, u: float) -> tuple[float, float, float]:
        lap = self.lap
        v, tr, leg = lap.speed, lap.ramp_time, lap.leg_time
        if u < tr:
            x = min(max(u / tr, 0.0), 1.0)
            return v * tr * (x**3 - x**4 / 2), v * (3 * x**2 - 2 * x**3), v / tr * 6 * x * (1 - x)
        if u > leg - tr:
            x = min(max((leg - u) / tr, 0.0), 1.0)
            return (lap.length - v * tr * (x**3 - x**4 / 2), v * (3 * x**2 - 2 * x**3),
                    -v / tr * 6 * x * (1 - x))
        return v * tr / 2 + v * (u - tr), v, 0.0

    def _timing(self, tau: float) -> tuple[float, float, float]:
        lap = self.lap
        tau = tau % lap.period
        if lap.path.closed:
            return (lap.speed * tau) % lap.length, lap.speed, 0.0
        leg = lap.leg_time
        back = tau - leg - lap.dwell_time
        if tau < leg:
            return self._ramp(min(max(tau, 0.0), leg))
        if 0.0 <= back < leg:
            s, sd, sdd = self._ramp(min(max(back, 0.0), leg))
            return lap.length - s, -sd, -sdd
        return (lap.length if back < 0 else 0.0), 0.0, 0.0

    def state(self, tau: float) -> tuple[Vec, Vec, Vec]:
        s, sd, sdd = self._timing(tau)
        i = min(max(bisect_right(self.s0, s) - 1, 0), len(self.s0) - 1)
        u = s - self.s0[i]
        if self.arc[i] > 0:
            r, sign = self.r[i], self.sign[i]
            phi = self.phi0[i] + sign * u / r
            c, n = math.cos(phi), math.sin(phi)
            cx, cz = self.center[i]
            pos = (cx + r * c, cz + r * n)
            tx, tz = -sign * n, sign * c
            kx, kz = -c / r, -n / r
        else:
            (sx, sz), (tx, tz) = self.start[i], self.dir[i]
            pos = (sx + tx * u, sz + tz * u)
            kx = kz = 0.0
        vel = (tx * sd, tz * sd)
        acc = (tx * sdd + kx * sd * sd, tz * sdd + kz * sd * sd)
        return pos, vel, acc
