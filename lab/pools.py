"""Where benchmark runs are evaluated: this process, local worker processes, or a Ray cluster.

Each pool maps a function over a list of argument tuples and returns the results in the
order given, whatever order the work finished in. Every benchmark run draws everything from
its own seed, so the same list gives the same results on any pool: that is what makes a
tuning study the same on 1 worker, K workers and a cluster.
"""

from __future__ import annotations

import os
import signal
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from multiprocessing import get_context
from typing import Any, Protocol

SINGLE_THREADED_BLAS = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1",
                        "MKL_NUM_THREADS": "1"}


Progress = Callable[[int, int], None] | None  # (runs done, runs in all)


class Pool(Protocol):
    workers: int

    def map(self, fn: Callable[..., Any], calls: Sequence[tuple],
            progress: Progress = None) -> list: ...

    def close(self) -> None: ...


class Serial:
    """Everything in this process: for one worker, and for tests."""

    workers = 1

    def map(self, fn: Callable[..., Any], calls: Sequence[tuple],
            progress: Progress = None) -> list:
        out = []
        for args in calls:
            out.append(fn(*args))
            if progress:
                progress(len(out), len(calls))
        return out

    def close(self) -> None:
        pass


class Processes:
    """K spawned worker processes, kept for the pool's life: starting a worker (imports,
    MuJoCo) costs about a second, so a study of hundreds of trials must not pay it each time."""

    def __init__(self, workers: int) -> None:
        self.workers = workers
        os.environ.update(SINGLE_THREADED_BLAS)  # read by each worker's numpy as it starts
        self._pool = ProcessPoolExecutor(workers, mp_context=get_context("spawn"),
                                         initializer=_leave_interrupts_to_the_parent)

    def map(self, fn: Callable[..., Any], calls: Sequence[tuple],
            progress: Progress = None) -> list:
        futures = [self._pool.submit(fn, *args) for args in calls]
        if progress:
            for done, _ in enumerate(as_completed(futures), start=1):
                progress(done, len(calls))
        return [future.result() for future in futures]

    def close(self) -> None:
        self._pool.shutdown(cancel_futures=True)


def _leave_interrupts_to_the_parent() -> None:
    """Ctrl+C reaches the whole process group: the parent stops the study and keeps what is
    done; a worker that died of it would only print a traceback."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class RayCluster:
    """Tasks on a Ray cluster. `address` is a cluster's address, or `auto`: the cluster this
    machine already belongs to if there is one, else a local one started here (with
    `workers` CPUs, or all of them)."""

    def __init__(self, address: str, workers: int | None = None) -> None:
        try:
            import ray
        except ImportError as error:
            raise RuntimeError("--ray needs Ray: pip install 'nudge[ray]'") from error
        self._ray = ray
        runtime_env = {"env_vars": dict(SINGLE_THREADED_BLAS)}
        if address == "auto":
            try:
                ray.init(address="auto", runtime_env=runtime_env, log_to_driver=False)
            except ConnectionError:
                ray.init(num_cpus=workers, runtime_env=runtime_env, log_to_driver=False,
                         include_dashboard=False)
        else:
            ray.init(address=address, runtime_env=runtime_env, log_to_driver=False)
        self.workers = int(ray.cluster_resources().get("CPU", 1))
        self._remote: dict[Callable, Any] = {}

    def map(self, fn: Callable[..., Any], calls: Sequence[tuple],
            progress: Progress = None) -> list:
        remote = self._remote.get(fn)
        if remote is None:
            remote = self._remote[fn] = self._ray.remote(fn)
        # an argument shared by every call (the rule set being measured) is sent once
        shared: dict[int, Any] = {}
        refs = []
        for args in calls:
            sent = []
            for arg in args:
                if isinstance(arg, Shared):
                    if id(arg) not in shared:
                        shared[id(arg)] = self._ray.put(arg)
                    sent.append(shared[id(arg)])
                else:
                    sent.append(arg)
            refs.append(remote.remote(*sent))
        if progress:
            pending = list(refs)
            while pending:
                _, pending = self._ray.wait(pending)
                progress(len(refs) - len(pending), len(refs))
        return self._ray.get(refs)

    def close(self) -> None:
        self._ray.shutdown()


class Shared:
    """Marks an argument that every call of one `map` shares, so a cluster ships it once."""


def make_pool(workers: int | None = None, ray: str | None = None) -> Pool:
    if ray is not None:
        return RayCluster(ray, workers)
    count = workers or os.cpu_count() or 1
    return Serial() if count <= 1 else Processes(count)
