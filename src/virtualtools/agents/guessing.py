"""The guessing baseline (§3.2): placements drawn uniformly from all legal ones.

Exactly: for each tool, p = successful / legal points on a grid of every legal position (the
levels package's grid, ``step`` px apart, at cell centres by default), deterministic physics.
A guess picks a tool uniformly, so one placement succeeds with p(level) = mean over tools, and
the attempt distribution is geometric: P(solved at k) = (1 - p)^(k-1) p for k = 1..10, and
P(unsolved) = (1 - p)^10 (PAPER-METRICS G1-G3). ``write_guessing_stats`` writes the published
``guessing_stats.csv`` (rows ``level,tool,p``, no header). :class:`Guessing` plays the same
baseline as an agent, for run files.
"""

from __future__ import annotations

import csv
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..levels.grid_rate import GridRate, grid_rate
from ..portable import powi
from ..world import Level
from .base import MAX_ATTEMPTS, Environment
from .prior import UniformPrior

STEP = 10  # px; the grid's error is checked against Monte-Carlo sampling in the tests


def tool_rates(
    level: Level, *, step: int = STEP, offset: float | None = None, executor: Any = None
) -> dict[str, GridRate]:
    """Per tool: the grid's legal points, its successes and the rate (see the module note)."""
    off = step / 2 if offset is None else offset
    return {t: grid_rate(level, t, step=step, offset=off, executor=executor) for t in level.tool_order}


def level_rate(rates: Mapping[str, GridRate | float]) -> float:
    """p(level): the mean over tools (a guess picks its tool uniformly)."""
    ps = [r.rate if isinstance(r, GridRate) else float(r) for r in rates.values()]
    return float(np.mean(ps))


def attempt_distribution(p: float, max_attempts: int = MAX_ATTEMPTS) -> np.ndarray:
    """P(first success at placement k) for k = 1..max_attempts, then P(unsolved), summing to 1."""
    k = np.arange(1, max_attempts + 1)
    solved = powi(1 - p, k - 1) * p
    return np.append(solved, powi(1 - p, max_attempts))


def write_guessing_stats(rates: Mapping[str, Mapping[str, GridRate | float]], path: str | Path) -> None:
    """``guessing_stats.csv`` as published: one ``level,tool,p`` row per level and tool."""
    tmp = Path(f"{path}.tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        for lvl, per_tool in rates.items():
            for tool, r in per_tool.items():
                w.writerow([lvl, tool, repr(r.rate if isinstance(r, GridRate) else float(r))])
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


class Guessing:
    """An agent that guesses: a uniform tool at a uniform legal position, every attempt."""

    def play(self, env: Environment, rng: np.random.Generator) -> None:
        prior = UniformPrior(env.level)
        while not env.done:
            tool, pos = prior.sample_actions(1, rng)[0]
            env.act(tool, pos)
