"""A task's name can be reused: the scheduler's heap holds task objects, and an activation
left behind by a removed task must never run the task that now has its name."""

from __future__ import annotations

from nudge.runtime.scheduler import Scheduler


def test_a_name_removed_and_added_again_runs_only_the_new_task():
    calls: list[tuple[str, float]] = []
    scheduler = Scheduler()
    scheduler.add("agent", 0.1, lambda t: calls.append(("old", round(t, 9))))
    scheduler.run_until(0.15)  # old ran at 0.0 and 0.1; its next activation, 0.2, is queued
    scheduler.remove("agent")
    scheduler.add("agent", 0.1, lambda t: calls.append(("new", round(t, 9))), phase=0.25)
    scheduler.run_until(0.5)
    assert calls == [("old", 0.0), ("old", 0.1), ("new", 0.25), ("new", 0.35), ("new", 0.45)]


def test_a_task_that_replaces_itself_hands_over_to_its_successor():
    calls: list[tuple[str, float]] = []
    scheduler = Scheduler()

    def old(t: float) -> None:
        calls.append(("old", round(t, 9)))
        scheduler.remove("agent")
        scheduler.add("agent", 0.1, lambda t: calls.append(("new", round(t, 9))))

    scheduler.add("agent", 0.1, old)
    scheduler.run_until(0.25)
    # the successor is added at the old one's instant and runs there, after it
    assert calls == [("old", 0.0), ("new", 0.0), ("new", 0.1), ("new", 0.2)]
    assert scheduler.tasks["agent"].runs == 3
