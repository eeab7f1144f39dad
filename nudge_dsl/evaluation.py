"""What evaluating an agent gives: per-rule activations and the confidence change, for a
batch of impulses (`Evaluation`) or for one (`OneEvaluation`).

Both the agents' own generated functions (`compiler`) and the whole-network arrays
(`impulse`) hand these out, so they live below both.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, slots=True)
class Evaluation:
    """Results for a batch of N impulses; R rules, K reflex rules."""

    labels: tuple[str, ...]
    activations: np.ndarray  # (N, R) every rule's activation in [0, 1]
    delta: np.ndarray  # (N,) signed confidence change from excite/inhibit (and `otherwise`)
    dampen: np.ndarray  # (N,) pull toward zero, applied after delta
    level: np.ndarray | None  # (N,) a sensor agent's published value
    changes: np.ndarray  # (N, K) each reflex's parameter change (0 where it did not fire)


@dataclass(frozen=True, slots=True)
class OneEvaluation:
    """The same for one impulse, in plain floats."""

    labels: tuple[str, ...]
    activations: tuple[float, ...]
    delta: float
    dampen: float
    level: float | None
    changes: tuple[float, ...]

    def fired(self) -> list[tuple[str, float]]:
        """(rule label, activation) of every rule that fired, strongest first."""
        pairs = [(label, a) for label, a in zip(self.labels, self.activations, strict=True)
                 if a > 0.0]
        return sorted(pairs, key=lambda pair: -pair[1])
