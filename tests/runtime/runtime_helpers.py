"""Shared helpers of the runtime tests: a network on the shipped rules, and real impulses.

Impulses are made by the real feature code (`compute_features`) from a point and a force on
the current path, then posted on the blackboard as preprocessing would post them, so the
agent tests exercise the shipped rule files exactly as a run does.
"""

from __future__ import annotations

import numpy as np

from nudge.dsl import load_program
from nudge.rules import rules_dir
from nudge.runtime import keys
from nudge.runtime.carttraj import CartTraj
from nudge.runtime.features import compute_features, in_si
from nudge.runtime.network import Network
from nudge.runtime.records import ImpulseRecord
from nudge.sessions.recorder import EventLog

PROGRAM = load_program([rules_dir()])


class Rig:
    """A network with an event log and a hand that posts impulses."""

    def __init__(self, shape: str = "rectangle", *, width: float = 0.30, height: float = 0.20,
                 thickness: float = 0.06, jitter: float = 0.0, seed: int = 0):
        self.events = EventLog()
        self.traj = CartTraj(shape, width=width, height=height, thickness=thickness, period=8.0)
        self.net = Network(PROGRAM, start_shape=shape, traj=self.traj, jitter=jitter, seed=seed,
                           on_event=self.events)
        self.hand = self.net.board.client("test-hand", writes=[keys.IMPULSE])
        self.count = 0
        self.previous = None

    def push(self, point, force, *, duration: float = 0.3) -> ImpulseRecord:
        """Post an impulse at `point` with mean `force`, now, on the current path."""
        t = self.net.scheduler.now
        path = self.traj.path
        point, force = np.asarray(point, float), np.asarray(force, float)
        direction = path.tangent_at_point(point)
        features = compute_features(point, force, direction, path, duration=duration,
                                    t_start=t - duration, previous=self.previous)
        self.count += 1
        record = ImpulseRecord(self.count, t - duration, t, tuple(point), tuple(force),
                               float(np.hypot(*force)), duration, in_si(features))
        self.previous = _Previous(features, tuple(force), t)
        self.hand.set(keys.IMPULSE, record)
        return record

    def run(self, seconds: float) -> None:
        self.net.run_until(self.net.scheduler.now + seconds)

    def confidence(self, agent: str) -> float:
        return self.net.agents[agent].confidence

    def shape(self) -> str:
        return self.net.value(keys.SHAPE)


class _Previous:
    """What compute_features needs of the previous impulse."""

    def __init__(self, features, mean_force, t_end):
        self.features = features
        self.mean_force = mean_force
        self.t_end = t_end
