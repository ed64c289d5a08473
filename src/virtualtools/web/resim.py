"""The server's re-simulation of placements, off the request path.

A placement event is acknowledged once it is committed to the event log; its row in
``placements`` then has no server outcome yet (``server_legal`` is NULL: pending). This module
fills it in with the same core the page ran (legality, then the simulation), sets the match flag
and marks the level solved when the server's simulation succeeds. The database is the queue:
a worker thread takes the oldest pending placements in batches, so placements left pending by a
killed server are picked up when the next one starts. Whatever needs an outcome now (moving on
from a level, the page's state after a reload, the exports) settles the pending placements it
depends on in its own thread first (:meth:`Resimulator.settle`).
"""

from __future__ import annotations

import logging
import os
import threading
import time
from collections import defaultdict
from typing import Any

import sqlalchemy as sa

from ..world import check_many, native, simulate_many
from .models import Assignment, Placement

log = logging.getLogger(__name__)

# Placements per engine request: small enough that a request that settles its own placements
# inline waits for at most one batch of the worker's (a simulation takes ~5 ms).
BATCH = 16
# How much lower `vtools serve` makes the CPU priority (nice) of the process's node worker
# when the re-simulations run in one (VT_ENGINE=node, or the native core not built): under
# load the acknowledgements come first and the backlog waits. (Not by default: in a process
# that simulates for other reasons, tests for one, it would slow those too, and a nice value
# cannot be raised back.)
NICE = 10
# While events are being committed back to back, the worker waits (up to MAX_DEFER seconds
# between batches) so that it does not take the CPU the acknowledgements need.
BUSY_S = 0.02
MAX_DEFER = 2.0


def pending_filter(session_id: str | None = None):
    cond = Placement.server_legal.is_(None)
    return cond if session_id is None else sa.and_(cond, Placement.session_id == session_id)


class Resimulator:
    """Re-simulates pending placements: in a background thread (:meth:`start`), or inline."""

    def __init__(self, store, batch: int = BATCH):
        self.store = store
        self.batch = batch
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._skipped: set[str] = set()  # levels this experiment lacks (data of another config)
        self._failed: set[int] = set()  # placements the core failed on, alone (left pending)
        self.done = 0  # placements this process has re-simulated
        self.errors = 0
        self._reniced: int | None = None  # the node worker last given the lower priority
        self.nice = 0

    # -- the worker ---------------------------------------------------------------------------

    def start(self, nice: int = 0) -> None:
        """Start the worker; it first takes whatever an earlier server left pending. ``nice``:
        lower the node worker's CPU priority by this much (see NICE)."""
        self.nice = nice
        if self._thread is None or not self._thread.is_alive():
            self._stop.clear()
            self._thread = threading.Thread(target=self._run, name="vtools-resim", daemon=True)
            self._thread.start()

    def stop(self, timeout: float = 30) -> None:
        """Stop the worker after its current batch (what is left stays pending in the database)."""
        self._stop.set()
        self._wake.set()
        if self._thread is not None:
            self._thread.join(timeout)
            self._thread = None

    def notify(self) -> None:
        """New placements were committed."""
        self._wake.set()

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def _lower_priority(self) -> None:
        # The node process only: a lower-priority Python thread would hold the GIL while
        # descheduled and stall the requests (priority inversion).
        if not self.nice:
            return
        try:
            base = os.getpriority(os.PRIO_PROCESS, os.getpid())
            # The engine the re-simulations run on (the engine interface): the node worker has a
            # process to renice; the native core steps in this process's thread, which is left
            # alone (the same priority inversion), and no node worker is started for it.
            pid = getattr(native.engine(), "pid", None)
            if pid is not None and pid != self._reniced:
                os.setpriority(os.PRIO_PROCESS, pid, min(19, base + self.nice))
                self._reniced = pid
        except (OSError, AttributeError):
            pass

    def _defer(self) -> None:
        c = getattr(self.store, "committer", None)
        waited = 0.0
        while c is not None and waited < MAX_DEFER and not self._stop.is_set():
            if time.monotonic() - c.last_commit > BUSY_S:
                return
            self._stop.wait(BUSY_S)
            waited += BUSY_S

    def _run(self) -> None:
        while not self._stop.is_set():
            self._lower_priority()
            self._defer()
            # Cleared before looking, so a placement committed while a batch runs wakes it again.
            self._wake.clear()
            try:
                n = self.step()
            except Exception:  # noqa: BLE001 - logged; the placements stay pending, retried later
                self.errors += 1
                log.exception("re-simulating placements failed; retrying in 5 s")
                self._stop.wait(5)
                continue
            if n == 0:
                self._wake.wait(5)

    # -- one batch ----------------------------------------------------------------------------

    def step(self, session_id: str | None = None) -> int:
        """Re-simulate up to one batch of pending placements (of one session, or any); returns
        how many it took."""
        cols = (
            Placement.id,
            Placement.session_id,
            Placement.position,
            Placement.level,
            Placement.tool,
            Placement.x,
            Placement.y,
            Placement.client_legal,
            Placement.client_success,
        )
        q = sa.select(*cols).where(pending_filter(session_id)).order_by(Placement.id).limit(self.batch)
        if self._skipped:
            q = q.where(Placement.level.notin_(sorted(self._skipped)))
        if self._failed:
            q = q.where(Placement.id.notin_(sorted(self._failed)))
        with self.store.tx() as db:
            rows = db.execute(q).all()
        if not rows:
            return 0
        outcomes = self._compute(rows)
        done, solved = [], []
        for r in rows:
            if r.id not in outcomes:
                continue
            legal, success = outcomes[r.id]
            match = legal == r.client_legal and (not r.client_legal or success == r.client_success)
            done.append({"pid": r.id, "legal": legal, "success": success, "m": match})
            if success:
                solved.append({"sid": r.session_id, "pos": r.position})
        if done:
            # One statement for the batch (executemany): a row another thread settled meanwhile
            # is left as it is (the same result: the core is deterministic).
            p, a = Placement.__table__, Assignment.__table__
            with self.store.tx() as db:
                db.execute(
                    p.update()
                    .where(p.c.id == sa.bindparam("pid"), p.c.server_legal.is_(None))
                    .values(
                        server_legal=sa.bindparam("legal"),
                        server_success=sa.bindparam("success"),
                        match=sa.bindparam("m"),
                    ),
                    done,
                )
                if solved:
                    db.execute(
                        a.update()
                        .where(a.c.session_id == sa.bindparam("sid"), a.c.position == sa.bindparam("pos"))
                        .values(solved=True),
                        solved,
                    )
        self.done += len(outcomes)
        return len(rows)

    def _compute(self, rows) -> dict[int, tuple[bool, bool | None]]:
        by_level: dict[str, list[Any]] = defaultdict(list)
        for r in rows:
            by_level[r.level].append(r)
        out: dict[int, tuple[bool, bool | None]] = {}
        for name, group in by_level.items():
            entry = self.store.experiment.levels.get(name)
            if entry is None:
                log.warning("placements on level %r, which this experiment lacks, stay pending", name)
                self._skipped.add(name)
                continue
            try:
                out.update(self._outcomes(entry.level, group))
            except Exception:  # noqa: BLE001 - find the placement the core fails on
                for r in group:
                    try:
                        out.update(self._outcomes(entry.level, [r]))
                    except Exception:  # noqa: BLE001 - logged; it stays pending, not retried here
                        log.exception("the core failed to re-simulate placement %d; it stays pending", r.id)
                        self._failed.add(r.id)
                        self.errors += 1
        return out

    @staticmethod
    def _outcomes(level, rows) -> dict[int, tuple[bool, bool | None]]:
        out: dict[int, tuple[bool, bool | None]] = {}
        known = [r for r in rows if r.tool in level.tools]
        for r in rows:
            if r.tool not in level.tools:
                out[r.id] = (False, None)  # a tool the level does not have: never legal
        legal = check_many(level, [(r.tool, (r.x, r.y)) for r in known]) if known else []
        placed = [r for r, ok in zip(known, legal) if ok.legal]
        sims = simulate_many(level, [(r.tool, (r.x, r.y)) for r in placed], final_state=False) if placed else []
        for r, ok in zip(known, legal):
            out[r.id] = (ok.legal, None)
        for r, o in zip(placed, sims):
            out[r.id] = (True, o.success)
        return out

    def settle(self, session_id: str | None = None) -> int:
        """Re-simulate, in this thread, every pending placement (of one session, or all) that
        this experiment can; returns how many."""
        n = 0
        while True:
            k = self.step(session_id)
            if k == 0:
                return n
            n += k

    def status(self) -> dict[str, Any]:
        """The backlog: placements pending in the database, and this process's worker."""
        with self.store.tx() as db:
            pending = db.scalar(sa.select(sa.func.count()).select_from(Placement).where(pending_filter()))
            total = db.scalar(sa.select(sa.func.count()).select_from(Placement))
        return {
            "pending": int(pending),
            "placements": int(total),
            "worker_running": self.running,
            "resimulated_by_this_process": self.done,
            "errors": self.errors,
            "levels_skipped": sorted(self._skipped),
            "failed": len(self._failed),
        }
