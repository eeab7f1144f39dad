"""The blackboard and the scheduler, alone."""

from __future__ import annotations

import pytest

from nudge.runtime.blackboard import Blackboard, InProcessStore, UndeclaredKeyError
from nudge.runtime.scheduler import Scheduler


def test_writing_an_undeclared_key_raises_and_lists_the_declared_ones():
    board = Blackboard()
    client = board.client("width", reads=["impulse"], writes=["request.width"])
    with pytest.raises(UndeclaredKeyError, match="may not write 'shape'.*request.width"):
        client.set("shape", "cross")
    with pytest.raises(UndeclaredKeyError, match="may not read 'vote.token'"):
        client.get("vote.token")


def test_a_missing_key_reads_as_disconnected():
    client = Blackboard().client("a", reads=["confusion"])
    assert client.get("confusion") is None
    assert client.get("confusion", 0.5) == 0.5
    assert client.entry("confusion") is None


def test_entries_record_writer_and_time_and_families_cover_keys():
    now = [1.25]
    board = Blackboard(clock=lambda: now[0])
    writer = board.client("width", writes=["request.*"])
    reader = board.client("carttraj", reads=["request.*"])
    writer.set("request.width", 3)
    entry = reader.entry("request.width")
    assert (entry.value, entry.t, entry.writer) == (3, 1.25, "width")
    assert reader.keys("request.") == ["request.width"]


def test_a_store_that_overrides_get_is_the_one_clients_read():
    """Clients bind the in-process store's dictionary lookup for speed; a store of one's own
    (a subclass that counts, logs or forwards its reads) must still be asked."""
    class CountingStore(InProcessStore):
        def __init__(self) -> None:
            super().__init__()
            self.reads = 0

        def get(self, key):
            self.reads += 1
            return super().get(key)

    store = CountingStore()
    board = Blackboard(store=store)
    board.client("w", writes=["a"]).set("a", 1)
    reader = board.client("r", reads=["a"])
    assert reader.get("a") == 1 and reader.get("a") == 1
    assert store.reads == 2


def test_two_blackboards_share_nothing():
    first, second = Blackboard(), Blackboard()
    first.client("a", writes=["x"]).set("x", 1)
    assert second.client("b", reads=["x"]).get("x") is None


def test_tasks_run_at_their_rates_in_time_order():
    order: list[tuple[float, str]] = []
    scheduler = Scheduler()
    scheduler.add("fast", 0.01, lambda t: order.append((t, "fast")))
    scheduler.add("slow", 0.05, lambda t: order.append((t, "slow")), phase=0.02)
    scheduler.run_until(1.0)
    assert sum(name == "fast" for _, name in order) == 101
    assert sum(name == "slow" for _, name in order) == 20
    assert [t for t, _ in order] == sorted(t for t, _ in order)


def test_jitter_is_seeded_and_keeps_the_mean_rate():
    def activations(seed: int) -> list[float]:
        times: list[float] = []
        scheduler = Scheduler(jitter=0.3, seed=seed)
        scheduler.add("agent", 0.02, times.append)
        scheduler.run_until(10.0)
        return times

    assert activations(1) == activations(1)
    assert activations(1) != activations(2)
    gaps = [b - a for a, b in zip(activations(3), activations(3)[1:], strict=False)]
    assert min(gaps) < 0.016 and max(gaps) > 0.024
    assert sum(gaps) / len(gaps) == pytest.approx(0.02, rel=0.03)


def test_removed_task_stops_and_errors_go_to_the_handler():
    calls: list[str] = []
    faults: list[str] = []
    scheduler = Scheduler(on_error=lambda task, t, error: faults.append(task.name))
    scheduler.add("ok", 0.1, lambda t: calls.append("ok"))
    scheduler.add("bad", 0.1, lambda t: 1 / 0)
    scheduler.run_until(0.05)
    scheduler.remove("ok")
    scheduler.run_until(1.0)
    assert calls == ["ok"]
    assert len(faults) == 11
    with pytest.raises(ZeroDivisionError):
        strict = Scheduler()
        strict.add("bad", 0.1, lambda t: 1 / 0)
        strict.run_until(0.0)
