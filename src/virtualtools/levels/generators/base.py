"""What every level template shares: declared parameter ranges, a version, a solution region
and the paper's solvability filter (S3.2).

A template is a pure function ``build(params, tools) -> Level`` plus ``region(params)``, the
rectangle placements are sampled from. ``Template.generate(seed)`` draws parameters and tools,
rejects degenerate draws (:class:`DegenerateLevel`, with a named reason), and keeps an instance
only if the no-action run fails and 3%–80% of 100 legal placements sampled from the region
succeed; the budget of draws is bounded.

A template may set ``prescreen`` (k > 0): the first k of the 100 placements are simulated
first, and a draw none of them solves is rejected as ``too-hard`` without simulating the rest.
A kept level's recorded rate is still the exact share over all 100; the prescreen only drops
some borderline draws early, which makes templates with many hard draws (Catapult) cheaper.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ...errors import VirtualToolsError
from ...world import Level
from ...world.versions import engine_info
from ..batch import legal_mask, no_action_succeeds, successes
from ..build import DegenerateLevel
from ..tools import Tool, draw_tools

Params = dict[str, float]
Region = tuple[float, float, float, float]  # x0, y0, x1, y1

FILTER_PLACEMENTS = 100
FILTER_RANGE = (0.03, 0.80)
MAX_DRAWS = 60  # bounded rejection budget per generated level
CANDIDATES = 400  # region points drawn to find FILTER_PLACEMENTS legal ones


class GenerationFailed(VirtualToolsError):
    """No draw passed the filter within the budget; ``rejections`` counts the reasons."""

    def __init__(self, template: str, seed: int, rejections: Counter):
        self.rejections = rejections
        super().__init__(
            f"template {template!r}, seed {seed}: no level passed the filter in {MAX_DRAWS} draws ({dict(rejections)})"
        )


@dataclass(frozen=True)
class Template:
    """A seeded, parameterised level template; ``ranges`` is the one place its parameters are declared."""

    name: str
    version: int
    concept: str
    ranges: dict[str, tuple[float, float]]
    build: Callable[[Params, dict[str, Tool]], Level]
    region: Callable[[Params], Region]
    tool_pool: list[str] | None = None  # pool names; None means the whole pool
    tool_scale: tuple[float, float] = (0.7, 1.3)
    fixed: dict[str, Any] = field(default_factory=dict)
    prescreen: int = 0  # placements simulated first; none solving them rejects the draw early

    def draw(self, rng: np.random.Generator) -> Params:
        return {k: float(rng.uniform(lo, hi)) for k, (lo, hi) in self.ranges.items()}

    def solve_rate(self, level: Level, params: Params, rng: np.random.Generator) -> float:
        """Share of FILTER_PLACEMENTS legal placements (tool and point uniform in the region) that succeed."""
        x0, y0, x1, y1 = self.region(params)
        tools = rng.choice(level.tool_order, size=CANDIDATES)
        pts = np.column_stack([rng.uniform(x0, x1, CANDIDATES), rng.uniform(y0, y1, CANDIDATES)])
        actions = [(str(t), (round(float(x), 1), round(float(y), 1))) for t, (x, y) in zip(tools, pts, strict=False)]
        legal = [a for a, ok in zip(actions, legal_mask(level, actions), strict=False) if ok][:FILTER_PLACEMENTS]
        if len(legal) < FILTER_PLACEMENTS:
            raise DegenerateLevel("region-mostly-illegal", f"{len(legal)} legal of {CANDIDATES}")
        k = self.prescreen
        won = sum(successes(level, legal[:k])) if k else 0
        if k and not won:
            raise DegenerateLevel("too-hard", f"none of the first {k} placements succeed")
        return (won + sum(successes(level, legal[k:]))) / len(legal)

    def generate(self, seed: int) -> Level:
        rng = np.random.default_rng([seed, 0x7007])  # the second word keeps template streams apart from plain seeds
        rejections: Counter = Counter()
        for draw in range(MAX_DRAWS):
            params = self.draw(rng)
            tools = draw_tools(rng, 3, scale=self.tool_scale, names=self.tool_pool)
            try:
                level = self.build(params, tools)
                if no_action_succeeds(level):
                    raise DegenerateLevel("no-action-succeeds")
                rate = self.solve_rate(level, params, rng)
                if not FILTER_RANGE[0] <= rate <= FILTER_RANGE[1]:
                    raise DegenerateLevel("too-hard" if rate < FILTER_RANGE[0] else "too-easy", f"rate {rate:.2f}")
            except DegenerateLevel as e:
                rejections[e.reason] += 1
                continue
            meta = {
                "generator": self.name,
                "version": self.version,
                "seed": int(seed),
                "draw": draw,
                "filter_rate": rate,
                "filter_region": [round(v, 1) for v in self.region(params)],
                "params": {k: round(v, 3) for k, v in params.items()},
                "concept": self.concept,
                "engine": engine_info(),
            }
            return level.with_meta(meta).replace(name=f"{self.name}_{seed}")
        raise GenerationFailed(self.name, seed, rejections)
