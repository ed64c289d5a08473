"""Executors: anything with an order-preserving ``map(fn, items)`` and a ``workers`` count
(emcee's convention).

``Serial`` runs in this process; ``ProcessPool`` keeps a pool of processes, each with its own JS
worker; ``RayExecutor`` sends chunks to a Ray cluster (a local one unless an address is given).
Jobs are pure functions of their arguments, so every executor gives the same results.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
import socket
import threading
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from typing import Any, Protocol

from ..errors import DependencyNotInstalled, EngineError, VirtualToolsError


class Executor(Protocol):
    """What ``simulate_many`` and the runners need of an executor."""

    workers: int

    def map(self, fn: Callable, items: Iterable) -> Iterable: ...


class Serial:
    """This process, one item after the other."""

    workers = 1

    def map(self, fn: Callable, items: Iterable) -> Iterable:
        return map(fn, items)


def _pool_child_init() -> None:
    # A Ctrl-C reaches the whole process group; the owner handles it, not its pool. And a pool
    # child exits as soon as its owner has died (its JS worker follows), instead of waiting on
    # a queue that nobody will write to again.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    parent = mp.parent_process()
    if parent is not None:

        def watch() -> None:
            parent.join()
            os._exit(1)

        threading.Thread(target=watch, daemon=True, name="watch-owner").start()


class ProcessPool:
    """A persistent local process pool (spawned processes: safe beside the worker threads)."""

    def __init__(self, workers: int | None = None):
        if workers is not None and (not isinstance(workers, int) or isinstance(workers, bool) or workers < 1):
            raise VirtualToolsError(f"a process pool needs a positive number of workers, got {workers!r}")
        self.workers = workers or os.cpu_count() or 1
        self._pool: ProcessPoolExecutor | None = None

    def map(self, fn: Callable, items: Iterable) -> Iterator:
        if self._pool is None:
            self._pool = ProcessPoolExecutor(
                self.workers, mp_context=mp.get_context("spawn"), initializer=_pool_child_init
            )
        try:
            yield from self._pool.map(fn, items)
        except BrokenProcessPool:
            self.close()
            raise EngineError("a process of the pool died; the pool will be restarted on the next call") from None

    def close(self) -> None:
        """Stop the pool's processes (and so their JS workers)."""
        if self._pool is not None:
            self._pool.shutdown(cancel_futures=True)
            self._pool = None


class ClusterUnreachable(VirtualToolsError, ConnectionError):
    """A Ray address that does not answer (the message names it and how long was waited)."""


def check_reachable(address: str, timeout: float = 10.0) -> None:
    """Raise :class:`ClusterUnreachable` unless ``address`` ("HOST:PORT" or "ray://HOST:PORT")
    accepts a TCP connection within ``timeout`` seconds. ``auto`` and ``local`` are Ray's own
    lookups and are not probed. A wrong address then fails in seconds: ``ray.init`` itself
    retries an unanswered address for a minute or more."""
    if address in ("auto", "local"):
        return
    host, sep, port = address.removeprefix("ray://").rpartition(":")
    if not sep or not host or not port.isdigit():
        raise ClusterUnreachable(f"Ray address {address!r}: expected HOST:PORT (or ray://HOST:PORT, auto)")
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=timeout).close()
    except OSError as e:
        why = "no answer" if isinstance(e, TimeoutError) else (e.strerror or str(e))
        raise ClusterUnreachable(
            f"Ray address {address}: {why} within {timeout:g} s; is the head node started (ray start --head)?"
        ) from None


LOOPBACK = ("127.", "localhost", "[::1]", "::1")


@contextmanager
def _loopback_driver(ray: Any, address: str | None) -> Iterator[None]:
    """While connecting to a cluster on this machine's loopback address: Ray rewrites a
    loopback address to the machine's own network address before it connects (so that other
    nodes could reach it), where a cluster started on 127.0.0.1 (``ray start --head
    --node-ip-address 127.0.0.1``, ``ray.cluster_utils.Cluster``) does not listen, and the
    driver then waits on it without end. Ray's switch for single-machine platforms keeps the
    loopback address for the connection."""
    host = (address or "").removeprefix("ray://").rpartition(":")[0]
    if not host.startswith(LOOPBACK):
        yield
        return
    constants = ray._private.ray_constants
    before = constants.ENABLE_RAY_CLUSTER
    constants.ENABLE_RAY_CLUSTER = False
    try:
        yield
    finally:
        constants.ENABLE_RAY_CLUSTER = before


class RayExecutor:
    """Runs each chunk as a Ray task; ``address`` connects to an existing cluster (checked to
    answer within ``connect_timeout`` seconds first)."""

    def __init__(self, address: str | None = None, num_cpus: int | None = None, connect_timeout: float = 10.0):
        try:
            import ray
        except ImportError:
            raise DependencyNotInstalled("the Ray executor needs Ray: pip install 'virtualtools[ray]'") from None
        self._ray = ray
        if address and not ray.is_initialized():
            check_reachable(address, connect_timeout)
        if not ray.is_initialized():
            kwargs: dict[str, Any] = {"address": address} if address else {"num_cpus": num_cpus}
            with _loopback_driver(ray, address):
                ray.init(include_dashboard=False, log_to_driver=False, ignore_reinit_error=True, **kwargs)
        self.workers = int(ray.cluster_resources().get("CPU", 1))
        self._remote: dict[Callable, Any] = {}

    def map(self, fn: Callable, items: Iterable) -> Iterator:
        remote = self._remote.get(fn)
        if remote is None:
            remote = self._remote[fn] = self._ray.remote(fn)
        refs = [remote.remote(item) for item in items]
        done = 0
        try:
            for ref in refs:
                yield self._ray.get(ref)
                done += 1
        finally:
            for ref in refs[done:]:  # interrupted: what was not fetched is not wanted
                self._ray.cancel(ref)

    def close(self) -> None:
        """Disconnect from Ray (a local cluster started here stops)."""
        if self._ray.is_initialized():
            self._ray.shutdown()


_shared: dict[str, Any] = {}


def resolve_executor(executor: Any) -> Executor:
    """None/"serial", "pool", an int (pool size), "ray", or an object with ``map``."""
    if executor is None or executor == "serial":
        return Serial()
    if executor == "pool":
        return _shared.setdefault("pool", ProcessPool())
    if isinstance(executor, int) and not isinstance(executor, bool):
        if executor < 1:
            raise VirtualToolsError(f"a process pool needs a positive number of workers, got {executor}")
        return _shared.setdefault(f"pool{executor}", ProcessPool(executor))
    if executor == "ray":
        return _shared.setdefault("ray", RayExecutor())
    if hasattr(executor, "map"):
        return executor
    raise VirtualToolsError(f"unknown executor {executor!r}: use 'serial', 'pool', an int, 'ray' or an object with map")


def close_shared() -> None:
    """Stop the pools and the Ray connection that :func:`resolve_executor` started."""
    for ex in list(_shared.values()):
        ex.close()
    _shared.clear()
