"""Reading carttraj's reference at any instant, between two of its writes.

Carttraj publishes (position, velocity, acceleration) at its own rate; a faster reader (the
1 kHz servo, the kinematic plant) extrapolates to its own time with the published velocity
and acceleration instead of holding a stale point. At 100 Hz the worst error is at a jump of
acceleration (a corner fillet's start): 0.5 * da * dt^2, about 0.05 mm for 1 m/s^2.
"""

from __future__ import annotations

import numpy as np

from .blackboard import Entry


def reference_at(entry: Entry, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(position [m], velocity [m/s], acceleration [m/s^2]) of a REFERENCE entry at time t."""
    p, v, a = entry.value
    age = t - entry.t
    if age == 0.0:
        return p, v, a
    dv = a * age
    return p + (v + 0.5 * dv) * age, v + dv, a
