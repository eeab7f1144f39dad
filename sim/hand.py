"""The operator's hand as the simulated robots feel it: a force on the tool over time.

A plant asks the hand for its force every step, telling it where the tool is, so that a
hand can act at a place on the path as a person does. Who is behind the hand is not the
plant's business: a replayed script (`nudge.sessions.operator`), a simulated operator of
the perception benchmark (`nudge.lab.performer`), or nobody. Any object with this method
will do; nothing here imports them.
"""

from __future__ import annotations

from typing import Protocol


class Hand(Protocol):
    def force_xz(self, t: float, px: float, pz: float, vx: float, vz: float
                 ) -> tuple[float, float]:
        """The in-plane force on the tool [N] at time t [s], given the tool's position (px,
        pz) [m] and velocity (vx, vz) [m/s] in path coordinates."""
        ...

