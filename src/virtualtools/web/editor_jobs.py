"""The editor's long checks as jobs: one runs at a time, off the request path, and the page
polls its progress (a check of the guessing grid simulates hundreds of placements)."""

from __future__ import annotations

import itertools
import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from typing import Any

from ..errors import VirtualToolsError
from .errors import Conflict, NotFound

KEPT = 20  # finished jobs remembered for the page to read


class Progress:
    """What a job reports as it goes: ``total`` units of work, ``done`` so far, a ``stage``."""

    def __init__(self) -> None:
        self.total = 0
        self.done = 0
        self.stage = ""
        self._lock = threading.Lock()

    def advance(self, n: int = 1) -> None:
        """Count ``n`` more units done."""
        with self._lock:
            self.done += int(n)

    def add_total(self, n: int, stage: str | None = None) -> None:
        """Announce ``n`` more units of work (and what they are)."""
        with self._lock:
            self.total += int(n)
            if stage is not None:
                self.stage = stage


class Jobs:
    """Run jobs one at a time in a worker thread; refuse a new one while one runs."""

    def __init__(self) -> None:
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="editor-job")
        self._ids = itertools.count(1)
        self._jobs: dict[str, dict[str, Any]] = {}
        self._lock = threading.Lock()

    def submit(self, kind: str, run: Callable[[Progress], dict[str, Any]]) -> str:
        """Start ``run(progress)``; its id. :class:`Conflict` while another job runs."""
        with self._lock:
            busy = [j for j in self._jobs.values() if j["state"] == "running"]
            if busy:
                raise Conflict(f"a {busy[0]['kind']} check is running; wait for it to finish")
            job_id = str(next(self._ids))
            job = {"kind": kind, "state": "running", "progress": Progress(), "result": None, "error": None}
            self._jobs[job_id] = job
            for old in list(self._jobs)[:-KEPT]:
                del self._jobs[old]
        self._pool.submit(self._run, job, run)
        return job_id

    def _run(self, job: dict[str, Any], run: Callable[[Progress], dict[str, Any]]) -> None:
        try:
            job["result"] = run(job["progress"])
            job["state"] = "done"
        except VirtualToolsError as e:
            job["error"], job["state"] = str(e), "failed"
        except Exception as e:  # noqa: BLE001 - a job's failure is reported to the page, not lost in a thread
            job["error"], job["state"] = f"the check failed: {type(e).__name__}: {e}", "failed"

    def status(self, job_id: str) -> dict[str, Any]:
        """The job's state ("running", "done", "failed"), progress and result or error."""
        job = self._jobs.get(job_id)
        if job is None:
            raise NotFound(f"no job {job_id!r} (finished jobs are kept for a while, then forgotten)")
        p: Progress = job["progress"]
        return {
            "kind": job["kind"],
            "state": job["state"],
            "done": p.done,
            "total": p.total,
            "stage": p.stage,
            "result": job["result"],
            "error": job["error"],
        }

    def close(self) -> None:
        """Stop taking jobs; a running one finishes in its thread."""
        self._pool.shutdown(wait=False, cancel_futures=True)
