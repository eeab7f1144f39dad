"""The blackboard: the only way agents talk to each other.

The paper's agents share Chimera state variables: named values that any agent may read and
the owner overwrites, with no queues and no synchronisation. We keep that model: an entry is
(key, value, time written, writer), the latest write wins, and a missing key reads as
`None`: the virtual sensor "looks disconnected" and the reader carries on.

As in py_trees, every agent registers the keys it reads and writes through a `Client`; a read
or write outside its registration raises `UndeclaredKeyError`. Unlike py_trees the blackboard
is an instance, not class-level global state, so that two networks (or two tests) never
share values. Storage sits behind the small `Store` protocol so that a distributed transport
could replace the in-process dictionary without touching any agent. Keys may be registered
with a trailing `*` to cover a family (`request.*`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from typing import Any, NamedTuple, Protocol


class Entry(NamedTuple):
    """One write. A named tuple, not a dataclass: the servo agents write thousands a second."""

    key: str
    value: Any
    t: float  # simulated time of the write [s]
    writer: str


# Builds an Entry without the Python-level `__new__` that NamedTuple generates: the same
# object, for a third of the cost, on the path of every write (several per simulated ms).
_new_entry = tuple.__new__


class UndeclaredKeyError(KeyError):
    """An agent touched a key it did not register; the message lists what it did register."""


class Store(Protocol):
    """Where entries live. In-process here; a network transport could implement the same."""

    def get(self, key: str) -> Entry | None: ...

    def put(self, entry: Entry) -> None: ...

    def delete(self, key: str) -> None: ...

    def keys(self) -> Iterable[str]: ...


class InProcessStore:
    def __init__(self) -> None:
        self._entries: dict[str, Entry] = {}
        self.generation = 0  # changes when the set of keys changes, so listings can be cached

    def get(self, key: str) -> Entry | None:
        return self._entries.get(key)

    def fast_get(self) -> Callable[[str], Entry | None]:
        """`get` without its frame, for a client to bind once: every read of every agent
        comes here (thousands a simulated second). A subclass that overrides `get` gets its
        own method back."""
        return self._entries.get if type(self).get is InProcessStore.get else self.get

    def put(self, entry: Entry) -> None:
        if entry.key not in self._entries:
            self.generation += 1
        self._entries[entry.key] = entry

    def delete(self, key: str) -> None:
        if self._entries.pop(key, None) is not None:
            self.generation += 1

    def keys(self) -> Iterator[str]:
        return iter(list(self._entries))


def _covers(patterns: frozenset[str], prefixes: tuple[str, ...], key: str) -> bool:
    return key in patterns or any(key.startswith(prefix) for prefix in prefixes)


class Client:
    """One agent's view of the blackboard: only the keys it registered."""

    def __init__(self, board: Blackboard, name: str, reads: Iterable[str],
                 writes: Iterable[str]):
        self.board = board
        self.name = name
        self.reads = frozenset(reads)
        self.writes = frozenset(writes)
        self._readable = self.reads | self.writes
        self._read_prefixes = tuple(k[:-1] for k in self._readable if k.endswith("*"))
        self._write_prefixes = tuple(k[:-1] for k in self.writes if k.endswith("*"))
        self._family_cache: dict[str, tuple[int, list[str]]] = {}
        # The store's read and write and the clock, bound once: the hot path of every agent
        store = board.store
        lookup = getattr(store, "fast_get", None)
        self._lookup = lookup() if lookup is not None else store.get
        self._put, self._now = store.put, board.now

    def _check(self, key: str, writing: bool) -> None:
        if key in (self.writes if writing else self._readable):
            return  # the common case, on the 1 kHz path: one set lookup
        allowed = (_covers(self.writes, self._write_prefixes, key) if writing else
                   _covers(self._readable, self._read_prefixes, key))
        if not allowed:
            mode = "write" if writing else "read"
            declared = sorted(self.writes if writing else self.reads | self.writes)
            raise UndeclaredKeyError(f"agent '{self.name}' may not {mode} '{key}'; it declared: "
                                     f"{', '.join(declared) or 'nothing'}")

    def get(self, key: str, default: Any = None) -> Any:
        if key not in self._readable:  # inlined fast path of _check: this runs at 1 kHz
            self._check(key, writing=False)
        entry = self._lookup(key)
        return default if entry is None else entry.value

    def entry(self, key: str) -> Entry | None:
        if key not in self._readable:
            self._check(key, writing=False)
        return self._lookup(key)

    def keys(self, prefix: str) -> list[str]:
        """Keys present now under a registered family prefix (`request.`), sorted."""
        self._check(prefix + "*" if not prefix.endswith("*") else prefix, writing=False)
        generation = getattr(self.board.store, "generation", None)
        cached = self._family_cache.get(prefix)
        if generation is not None and cached is not None and cached[0] == generation:
            return cached[1]
        found = sorted(k for k in self.board.store.keys() if k.startswith(prefix))
        if generation is not None:
            self._family_cache[prefix] = (generation, found)
        return found

    def set(self, key: str, value: Any) -> None:
        if key not in self.writes:
            self._check(key, writing=True)
        self._put(_new_entry(Entry, (key, value, self._now(), self.name)))

    def clear(self, key: str) -> None:
        self._check(key, writing=True)
        self.board.store.delete(key)

    def emit(self, kind: str, **fields: Any) -> None:
        """Report an event for the run's log (shape and parameter changes, faults, ...)."""
        self.board.emit(kind, source=self.name, **fields)


class Blackboard:
    def __init__(self, *, clock: Callable[[], float] = lambda: 0.0, store: Store | None = None,
                 on_event: Callable[[str, dict], None] | None = None):
        self.store: Store = store or InProcessStore()
        self.now = clock
        self._on_event = on_event

    def client(self, name: str, *, reads: Iterable[str] = (),
               writes: Iterable[str] = ()) -> Client:
        return Client(self, name, reads, writes)

    def emit(self, kind: str, **fields: Any) -> None:
        if self._on_event is not None:
            self._on_event(kind, {"t": self.now(), **fields})

    def snapshot(self) -> dict[str, Entry]:
        """Every entry now: for recording and debugging, not for agents."""
        return {key: entry for key in self.store.keys()
                if (entry := self.store.get(key)) is not None}
