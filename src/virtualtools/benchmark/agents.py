"""The package's own agents (SSUP, its ablations, guessing) played on a setup's test levels,
written as an attempt log that :func:`~virtualtools.benchmark.scoring.score_log` scores.

They learn nothing across levels, so a fold's training levels are not used; each (fold, level,
run) is one independent run seeded from (seed, "fold/level", run) (``agents.base.run_seed``), so
the log does not depend on the executor. ``simulations`` is the number of imagined simulations
the agent ran before that placement and after the previous one. The SSUP family's object prior
needs a dynamic object; on a level without one (the Delivery template, whose target is the
placed tool) those agents sample from the uniform prior instead, with a note.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from .scoring import COLUMNS
from .setups import Setups


@dataclass(frozen=True)
class _Job:
    agent: str
    config: dict[str, Any] | None
    level: Any
    setup: str
    fold: int
    run: int
    seed: int
    attempts: int


def _play(job: _Job) -> list[tuple]:
    from ..agents.base import play
    from ..experiment.runner import make_agent

    attempts = play(make_agent(job.agent, job.config), job.level, job.seed, max_attempts=job.attempts)
    rows, before = [], 0
    for k, a in enumerate(attempts, 1):
        rows.append((job.setup, job.fold, job.level.name, k, a.tool, a.position[0], a.position[1],
                     "success" if a.success else "failure", a.simulations - before, job.run))  # fmt: skip
        before = a.simulations
        if a.success:
            break
    return rows


def agent_log(
    agent: str,
    setups: Setups,
    setup: str,
    *,
    runs: int = 1,
    seed: int = 0,
    config: dict[str, Any] | None = None,
    attempts: int = 10,
    people_levels: str | Path | None = None,
    executor: Any = None,
    progress: Callable[[int], None] | None = None,
    folds: Sequence[int] | None = None,
) -> pd.DataFrame:
    """``runs`` runs of ``agent`` (a name of ``vtools run --agent``) on every test level of every
    fold of ``setup``, ``attempts`` placements at most: the attempt log (``COLUMNS`` + run)."""
    from ..agents.base import run_seed
    from ..agents.ssup import VARIANTS
    from ..world.executors import resolve_executor
    from .baselines import chosen_folds

    chosen = chosen_folds(setups, setup, folds)
    levels = {n: setups.level(n, people_levels) for n in dict.fromkeys(lv for f in chosen for lv in f.test)}
    # The object prior needs a dynamic object; a level whose target is the placed tool itself
    # (the Delivery template) has none, so the SSUP family samples uniformly there instead.
    switched: list[str] = []
    if agent in VARIANTS and VARIANTS[agent].get("prior", (config or {}).get("prior", "object")) == "object":
        switched = [n for n, lv in levels.items() if not lv.dynamic_objects()]
    configs = {n: {**(config or {}), "prior": "uniform"} if n in switched else config for n in levels}
    jobs = [
        _Job(agent, configs[lv], levels[lv], setup, f.index, r, run_seed(seed, f"{f.index}/{lv}", r), attempts)
        for f in chosen
        for lv in f.test
        for r in range(runs)
    ]
    rows: list[tuple] = []
    for done in resolve_executor(executor).map(_play, jobs):
        rows += done
        if progress:
            progress(1)
    log = pd.DataFrame(rows, columns=[*COLUMNS, "run"])
    log.attrs["notes"] = (
        [f"note: {agent} used the uniform prior on {len(switched)} level(s) with no dynamic object: {switched[:6]}"]
        if switched
        else []
    )
    return log
