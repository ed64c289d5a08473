"""The exact guessing rate of a tool: the share of successful placements among all legal
placements on a fixed grid, deterministic physics.

Definition (stored with each bundled level as ``meta.guessing_grid``): positions
x, y ∈ {offset, offset + step, ...} < 600 with ``step`` = 20 px and ``offset`` = 10 px (900
points); illegal points are left out; each legal point is simulated for 20 world-seconds without
noise. The rate is successes / legal points. The successful points are stored too, so a coarser
grid with the same offset (a subset of this one) can be recomputed and compared exactly.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..world import Level
from .batch import legal_mask, successes

STEP = 20
OFFSET = 10


@dataclass(frozen=True)
class GridRate:
    tool: str
    legal: int
    successes: int
    hits: tuple[tuple[float, float], ...]  # the successful grid points

    @property
    def rate(self) -> float:
        return self.successes / self.legal if self.legal else 0.0


def grid(step: int = STEP, offset: int = OFFSET) -> list[tuple[float, float]]:
    """The grid points x, y in {offset, offset + step, ...} < 600."""
    vals = np.arange(offset, 600, step, dtype=float)
    return [(float(x), float(y)) for x in vals for y in vals]


def grid_rate(
    level: Level,
    tool: str,
    *,
    step: int = STEP,
    offset: int = OFFSET,
    executor: Any = None,
    progress: Callable[[int], None] | None = None,
) -> GridRate:
    """The guessing rate of ``tool`` on the grid ``step``/``offset``; ``progress(n)`` is called
    as each chunk of ``n`` legal points has been simulated."""
    points = grid(step, offset)
    legal = [p for p, ok in zip(points, legal_mask(level, [(tool, p) for p in points]), strict=False) if ok]
    won = successes(level, [(tool, p) for p in legal], executor=executor, progress=progress)
    hits = tuple(p for p, w in zip(legal, won, strict=False) if w)
    return GridRate(tool, len(legal), len(hits), hits)


def guessing_rates(
    level: Level, *, step: int = STEP, offset: int = OFFSET, executor: Any = None
) -> dict[str, GridRate]:
    return {t: grid_rate(level, t, step=step, offset=offset, executor=executor) for t in level.tool_order}
