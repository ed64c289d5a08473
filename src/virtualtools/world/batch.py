"""Many simulations at once: ``simulate_many`` splits a batch into chunks, each one request to
a JS worker, and runs the chunks on an executor (in-process, a process pool, or Ray). Jobs are
pure (level + actions + noise + seeds -> outcomes), so every executor gives the same results."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from ..errors import PlacementError
from .bridge import engine
from .level import Level
from .noise import NoiseModel
from .outcome import Outcome
from .simulate import _position, _tool, core_options, level_key

Action = tuple[str, Sequence[float]]
CHUNKS_PER_WORKER = 2


def run_chunk(payload: tuple[str, dict, list[dict], dict]) -> list[dict]:
    """One chunk in whichever process runs it; the level is prepared once per worker."""
    key, level_dict, jobs, options = payload
    return engine().request("simulate", level_key=key, level_dict=level_dict, jobs=jobs, options=options)["results"]


def job_seeds(seeds: int | Sequence[int] | None, n: int) -> list[int]:
    """Per-simulation 32-bit seeds: a list is used as is; an int (default 0) is expanded."""
    if seeds is None or isinstance(seeds, int | np.integer):
        return [int(s) for s in np.random.SeedSequence(int(seeds or 0)).generate_state(n, dtype=np.uint32)]
    seeds = list(seeds)
    if len(seeds) != n:
        raise PlacementError(f"got {len(seeds)} seeds for {n} actions")
    return [int(s) % 2**32 for s in seeds]


def simulate_many(
    level: Level,
    actions: Sequence[Action],
    noise: NoiseModel | None = None,
    seeds: int | Sequence[int] | None = None,
    *,
    executor: Any = None,
    path: bool = False,
    max_time: float = 20.0,
    stop_early: bool = True,
    chunk_size: int | None = None,
    final_state: bool = False,
    progress: Callable[[int], None] | None = None,
) -> list[Outcome]:
    """Simulate ``actions`` (tool name, (x, y)) on ``level``; outcomes come back in order.

    With ``noise``, simulation i uses seed ``seeds[i]`` (or seeds expanded from an int), so a
    batch is reproducible on any executor. ``executor``: None or "serial" (this process),
    "pool" or an int (a local process pool), "ray", or any object with ``map``.
    """
    from ..experiment.executors import resolve_executor

    jobs: list[dict[str, Any]] = []
    for tool, pos in actions:
        x, y = _position(pos)
        # tool None: the level with no action (the reward's baseline).
        jobs.append({"tool": None if tool is None else _tool(level, tool), "pos": [x, y]})
    if noise is not None and not noise.is_zero:
        core = noise.to_core()
        for job, s in zip(jobs, job_seeds(seeds, len(jobs))):
            job["noise"] = core
            job["seed"] = s
    if not jobs:
        return []
    key, d = level_key(level)
    options = core_options(max_time, stop_early, path, final_state)
    ex = resolve_executor(executor)
    workers = getattr(ex, "workers", 1)
    # Simulations differ in length (success, early stop, full 20 s), so jobs are dealt round
    # robin into a few chunks per worker: balanced work, one request per chunk.
    n_chunks = 1 if workers == 1 else min(len(jobs), workers * CHUNKS_PER_WORKER)
    if chunk_size:
        n_chunks = max(n_chunks, -(-len(jobs) // chunk_size))
    chunks = [(key, d, jobs[i::n_chunks], options) for i in range(n_chunks)]
    out: list[Outcome | None] = [None] * len(jobs)
    for i, results in enumerate(ex.map(run_chunk, chunks)):
        for j, r in zip(range(i, len(jobs), n_chunks), results):
            out[j] = Outcome.from_core(r, with_path=path)
        if progress:
            progress(len(results))
    return out  # type: ignore[return-value]
