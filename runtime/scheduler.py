"""Periodic tasks in simulated time: every agent runs at its own rate and phase.

The paper's agents are unsynchronised periodic tasks on several processors (the servo near
1 kHz, the slow dynamics near 100 Hz, preprocessing some hundreds of Hz, perception tens of
Hz). Here they share one simulated clock: each task fires at phase + k * period, tasks due at
the same instant run in the order they were added, and nothing depends on the wall clock, so
a run is deterministic. `jitter` perturbs every period by a seeded random fraction, so tests
can show that decisions do not hang on the relative timing of agents.

A task that raises is not the scheduler's business: `on_error` decides (the network records a
fault and removes the agent); without it the error propagates.
"""

from __future__ import annotations

import heapq
import itertools
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

TaskFn = Callable[[float], None]


@dataclass
class Task:
    name: str
    period: float  # [s]
    fn: TaskFn
    phase: float = 0.0  # [s] first activation
    runs: int = 0
    _removed: bool = field(default=False, repr=False)


class Scheduler:
    def __init__(self, *, jitter: float = 0.0, seed: int = 0,
                 on_error: Callable[[Task, float, BaseException], None] | None = None):
        if not 0.0 <= jitter < 1.0:
            raise ValueError(f"jitter is a fraction of the period in [0, 1), got {jitter}")
        self.jitter = jitter
        self.on_error = on_error
        self.now = 0.0
        self._rng = np.random.default_rng(seed)
        self._tasks: dict[str, Task] = {}
        # (due time, order added, task): the order breaks ties, so tasks are never compared
        self._heap: list[tuple[float, int, Task]] = []
        self._order = itertools.count()

    @property
    def tasks(self) -> dict[str, Task]:
        return dict(self._tasks)

    def add(self, name: str, period: float, fn: TaskFn, *, phase: float = 0.0) -> Task:
        if name in self._tasks:
            raise ValueError(f"a task named '{name}' is already scheduled")
        if period <= 0:
            raise ValueError(f"task '{name}': period must be positive, got {period}")
        task = Task(name, period, fn, phase)
        self._tasks[name] = task
        heapq.heappush(self._heap, (max(self.now, phase), next(self._order), task))
        return task

    def remove(self, name: str) -> None:
        """Stop a task; its pending activation is dropped lazily."""
        task = self._tasks.pop(name, None)
        if task is not None:
            task._removed = True

    def _step_period(self, task: Task) -> float:
        if self.jitter == 0.0:
            return task.period
        return task.period * (1.0 + self._rng.uniform(-self.jitter, self.jitter))

    def advance_to(self, t: float) -> None:
        """Set the clock to t (never back) without running anything: an outside caller
        writing at t between two runs (runtime/engine.py)."""
        self.now = max(self.now, t)

    def run_until(self, t_end: float) -> None:
        """Run every activation due at or before `t_end`, in time order."""
        heap, order, jittered = self._heap, self._order, self.jitter != 0.0
        limit = t_end + 1e-12
        # The hot loop of every run (several thousand activations per simulated second):
        # the due entry is left at the top while it runs and then replaced in one sift. A
        # task added meanwhile is due no earlier and has a later order, so it sorts after it.
        # The heap holds the task itself, so a removed one is known by its flag, not by a
        # lookup of its name.
        while heap and heap[0][0] <= limit:
            t, _, task = heap[0]
            if task._removed:
                heapq.heappop(heap)
                continue
            self.now = t
            try:
                task.fn(t)
            except Exception as error:  # noqa: BLE001 - handed to on_error
                if self.on_error is None:
                    raise
                self.on_error(task, t, error)
            task.runs += 1
            if task._removed:
                heapq.heappop(heap)
            else:
                due = t + (self._step_period(task) if jittered else task.period)
                heapq.heapreplace(heap, (due, next(order), task))
        self.now = max(self.now, t_end)
