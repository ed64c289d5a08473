"""Executors: anything with an order-preserving ``map(fn, items)`` (emcee's convention).

Serial runs in this process; ``ProcessPool`` keeps a pool of processes, each with its own JS
worker; ``RayExecutor`` sends chunks to a Ray cluster (a local one unless an address is given).
"""

from __future__ import annotations

import multiprocessing as mp
import os
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from ..errors import DependencyNotInstalled, VirtualToolsError


class Serial:
    workers = 1

    def map(self, fn: Callable, items: Iterable) -> Iterable:
        return map(fn, items)


class ProcessPool:
    """A persistent local process pool (spawned processes: safe beside the worker threads)."""

    def __init__(self, workers: int | None = None):
        self.workers = workers or os.cpu_count() or 1
        self._pool: ProcessPoolExecutor | None = None

    def map(self, fn: Callable, items: Iterable) -> Iterable:
        if self._pool is None:
            self._pool = ProcessPoolExecutor(self.workers, mp_context=mp.get_context("spawn"))
        return self._pool.map(fn, items)

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None


class RayExecutor:
    """Runs each chunk as a Ray task; ``address`` connects to an existing cluster."""

    def __init__(self, address: str | None = None, num_cpus: int | None = None):
        try:
            import ray
        except ImportError:
            raise DependencyNotInstalled("the Ray executor needs Ray: pip install 'virtualtools[ray]'") from None
        self._ray = ray
        if not ray.is_initialized():
            kwargs: dict[str, Any] = {"address": address} if address else {"num_cpus": num_cpus}
            ray.init(include_dashboard=False, log_to_driver=False, ignore_reinit_error=True, **kwargs)
        self.workers = int(ray.cluster_resources().get("CPU", 1))
        self._remote: dict[Callable, Any] = {}

    def map(self, fn: Callable, items: Iterable) -> Iterable:
        remote = self._remote.get(fn)
        if remote is None:
            remote = self._remote[fn] = self._ray.remote(fn)
        refs = [remote.remote(item) for item in items]
        for ref in refs:
            yield self._ray.get(ref)


_shared: dict[str, Any] = {}


def resolve_executor(executor: Any) -> Any:
    """None/"serial", "pool", an int (pool size), "ray", or an object with ``map``."""
    if executor is None or executor == "serial":
        return Serial()
    if executor == "pool":
        return _shared.setdefault("pool", ProcessPool())
    if isinstance(executor, int) and not isinstance(executor, bool):
        return _shared.setdefault(f"pool{executor}", ProcessPool(executor))
    if executor == "ray":
        return _shared.setdefault("ray", RayExecutor())
    if hasattr(executor, "map"):
        return executor
    raise VirtualToolsError(f"unknown executor {executor!r}: use 'serial', 'pool', an int, 'ray' or an object with map")
