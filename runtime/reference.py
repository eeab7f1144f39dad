"""Reading carttraj's reference at any instant, between two of its writes.

Carttraj publishes (position, velocity, acceleration) at its own rate; a faster reader (the
1 kHz servo, the kinematic plant) extrapolates to its own time with the published velocity
and acceleration instead of holding a stale point. At 100 Hz the worst error is at a jump of
acceleration (a corner fillet's start): 0.5 * da * dt^2, about 0.05 mm for 1 m/s^2.
"""

from __future__ import annotations

from .blackboard import Entry

Vec = tuple[float, float]


def reference_at(entry: Entry, t: float) -> tuple[Vec, Vec, Vec]:
    """(position [m], velocity [m/s], acceleration [m/s^2]) of a REFERENCE entry at time t.

    Plain floats, not numpy: this runs at 1 kHz on two-element vectors, where numpy's per-call
    cost would be most of the work."""
    (px, pz), (vx, vz), (ax, az) = entry.value
    age = t - entry.t
    if age == 0.0:
        return (px, pz), (vx, vz), (ax, az)
    half = 0.5 * age * age
    return ((px + vx * age + ax * half, pz + vz * age + az * half),
            (vx + ax * age, vz + az * age), (ax, az))
