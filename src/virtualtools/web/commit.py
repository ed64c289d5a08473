"""Group commit: one writer thread appends the events that arrive together in one transaction.

A commit costs a disk flush (SQLite's WAL with ``synchronous=FULL``: ~6 ms here; PostgreSQL's
WAL the same), so one transaction per event caps the store at ~150 events a second, and 100
clients sending back to back wait ~0.7 s each. Here every event that is waiting when the writer
is free goes into the next transaction, and an event that is refused changes nothing (a
failure of any other kind rolls the batch back and commits its events one by one); after the
one commit, each waiting request gets its acknowledgement. No
event is acknowledged before the commit that stores it, as before.
"""

from __future__ import annotations

import logging
import queue
import threading
import time
from collections.abc import Callable
from concurrent.futures import Future
from typing import Any

import sqlalchemy as sa

from .errors import WebError

log = logging.getLogger(__name__)

MAX_BATCH = 200  # events per transaction at most
_STOP = object()


class GroupCommitter:
    """Runs ``job(db)`` functions in shared transactions; ``submit`` returns a Future of the
    job's result, set only after the transaction committed (or of its exception)."""

    def __init__(self, tx: Callable[[], Any], after_commit: Callable[[list[Any]], None] | None = None):
        # tx: the store's transaction context manager (SQLite: takes the store's write lock).
        self._tx = tx
        self._after = after_commit
        self._q: queue.SimpleQueue = queue.SimpleQueue()
        self._thread: threading.Thread | None = None
        self._start_lock = threading.Lock()
        self.batches = 0
        self.jobs = 0
        self.last_commit = 0.0  # time.monotonic() of the last commit

    def submit(self, job: Callable[[Any], Any]) -> Future:
        """Queue ``job``; its Future resolves once the transaction holding it has committed."""
        fut: Future = Future()
        self._ensure_thread()
        self._q.put((job, fut))
        return fut

    def run(self, job: Callable[[Any], Any]) -> Any:
        """``submit(job)`` and wait for the result."""
        return self.submit(job).result()

    def _ensure_thread(self) -> None:
        if self._thread is not None and self._thread.is_alive():
            return
        with self._start_lock:
            if self._thread is None or not self._thread.is_alive():
                self._thread = threading.Thread(target=self._loop, name="vtools-commit", daemon=True)
                self._thread.start()

    def close(self, timeout: float = 30) -> None:
        """Finish what is queued, then stop the writer."""
        if self._thread is not None and self._thread.is_alive():
            self._q.put(_STOP)
            self._thread.join(timeout)
        self._thread = None

    def _loop(self) -> None:
        while True:
            batch = [self._q.get()]
            while len(batch) < MAX_BATCH:
                try:
                    batch.append(self._q.get_nowait())
                except queue.Empty:
                    break
            stop = any(item is _STOP for item in batch)
            batch = [item for item in batch if item is not _STOP]
            if batch:
                self._commit(batch)
            if stop:
                return

    def _commit(self, batch: list[tuple[Callable, Future]]) -> None:
        done: list[tuple[Future, Any, BaseException | None]] = []
        try:
            with self._tx() as db:
                for job, fut in batch:
                    # The ORM's changes are flushed once, at the commit, so those pending now
                    # may be the earlier jobs'; what this job adds to them is what counts.
                    before = _pending(db)
                    try:
                        done.append((fut, job(db), None))
                    except WebError as e:
                        # A refusal: jobs raise these before changing anything (flow.apply's
                        # rule), so the others in the transaction are unaffected. The check
                        # below is the safety net: a refusal after a change fails the batch.
                        if _pending(db) != before:
                            raise _Partial(e) from e
                        done.append((fut, None, e))
        except Exception as e:  # noqa: BLE001 - the transaction failed and was rolled back
            if len(batch) == 1:
                self._alone(batch[0], e)
                return
            # Each on its own, so one bad event cannot take the others with it.
            log.warning("a group commit of %d events failed (%r); committing them one by one", len(batch), e)
            for item in batch:
                self._commit([item])
            return
        self.batches += 1
        self.jobs += len(batch)
        self.last_commit = time.monotonic()
        results = []
        for (job, _), (fut, result, exc) in zip(batch, done):
            if exc is None:
                # Jobs that cache what they committed (store._EventJob) learn it only now.
                if hasattr(job, "committed"):
                    job.committed()
                fut.set_result(result)
                results.append(result)
            else:
                fut.set_exception(exc)
        if self._after is not None:
            try:
                self._after(results)
            except Exception:  # noqa: BLE001 - the events are committed and acknowledged regardless
                log.exception("after-commit hook failed")

    def _alone(self, item: tuple[Callable, Future], e: BaseException) -> None:
        job, fut = item
        if isinstance(e, _Partial):
            e = e.__cause__ or e
        elif isinstance(e, sa.exc.IntegrityError) and not getattr(job, "_retried", False):
            # The same seq committed meanwhile by another server on the same database: once
            # more, and it is answered as a replay.
            job._retried = True
            self._commit([item])
            return
        fut.set_exception(e)


def _pending(db) -> tuple[int, int, frozenset[int]]:
    """The ORM changes not yet flushed: objects added, deleted, and which are modified (an
    object modified again by a later job is not told apart; the rule is the jobs' own)."""
    return len(db.new), len(db.deleted), frozenset(map(id, db.dirty))


class _Partial(Exception):
    """A job refused the event after changing the transaction: the batch is rolled back."""
