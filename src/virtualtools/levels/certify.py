"""Certifying a designed level: its exact guessing rates, a robust solution per solvable tool,
a few certified failures, and the ``meta`` record the bundled files carry.

A certified solution succeeds at its point and at all eight points ±2 px around it
(deterministic), and in at least 60% of 20 noisy runs at the paper's collision noise.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..world import Level, NoiseModel
from .batch import legal_mask, no_action_succeeds, simulate_batch, successes
from .build import DegenerateLevel
from .guessing import OFFSET, STEP, GridRate, grid, guessing_rates

PAPER_NOISE = NoiseModel(collision_direction=0.2, collision_elasticity=0.2)
NOISY_RUNS = 20
NOISY_MIN = 0.6
JITTER = [(dx, dy) for dx in (-2, 0, 2) for dy in (-2, 0, 2) if (dx, dy) != (0, 0)]
RATE_RANGE = (0.005, 0.30)  # the easiest tool's guessing rate


def noisy_success(level: Level, tool: str, pos: tuple[float, float], seed: int = 0) -> float:
    outs = simulate_batch(level, [(tool, pos)] * NOISY_RUNS, noise=PAPER_NOISE, seeds=seed)
    return sum(o.success for o in outs) / NOISY_RUNS


def robust_solution(level: Level, rate: GridRate, tries: int = 8) -> tuple[tuple[float, float], float] | None:
    """The grid hit with the most neighbouring hits that passes the jitter and noise checks."""
    hits = set(rate.hits)

    def support(p):
        return sum((p[0] + dx * STEP, p[1] + dy * STEP) in hits for dx in (-1, 0, 1) for dy in (-1, 0, 1))

    best: tuple[tuple[float, float], float] | None = None
    for p in sorted(hits, key=lambda p: (-support(p), p))[:tries]:
        around = [(rate.tool, (p[0] + dx, p[1] + dy)) for dx, dy in JITTER]
        if not all(legal_mask(level, around)) or not all(successes(level, around)):
            continue
        noisy = noisy_success(level, rate.tool, p)
        if best is None or noisy > best[1]:
            best = (p, noisy)
        if noisy >= NOISY_MIN:
            break
    return best


def certified_failures(level: Level, rates: dict[str, GridRate], k: int = 3) -> list[dict[str, Any]]:
    """``k`` legal grid points that fail, spread over the tools (deterministic choice)."""
    out = []
    pts = grid(STEP, OFFSET)
    for i, (tool, r) in enumerate(rates.items()):
        hits = set(r.hits)
        cand = [p for p in pts[i * 97 % 50 :: 53] if p not in hits]
        ok = legal_mask(level, [(tool, p) for p in cand])
        legal = [p for p, good in zip(cand, ok, strict=True) if good]
        if legal:
            out.append({"tool": tool, "position": list(legal[len(legal) // 2])})
    return out[:k]


def certify(
    level: Level, *, concept: str, category: str, pair: str | None = None, executor: Any = None
) -> dict[str, Any]:
    """Compute the ``meta`` record of a designed level; raises DegenerateLevel if it is unfit."""
    if no_action_succeeds(level):
        raise DegenerateLevel("no-action-succeeds", level.name or "")
    rates = guessing_rates(level, executor=executor)
    best = max(r.rate for r in rates.values())
    if not RATE_RANGE[0] <= best <= RATE_RANGE[1]:
        raise DegenerateLevel("guessing-rate-out-of-range", f"{level.name}: easiest tool {best:.3f}")
    solutions, fragile, noisy = [], [], {}
    for tool, r in rates.items():
        found = robust_solution(level, r) if r.hits else None
        if found:
            # A solution that fails under people's noise is kept apart: it is not certified.
            (solutions if found[1] >= NOISY_MIN else fragile).append({"tool": tool, "position": list(found[0])})
            noisy[tool] = found[1]
    if not solutions:
        raise DegenerateLevel("no-robust-solution", level.name or "")
    meta: dict[str, Any] = {"concept": concept, "category": category}
    if pair:
        meta["pair"] = pair
    meta.update(
        {
            "solutions": solutions,
            "fragile_solutions": fragile,
            "failures": certified_failures(level, rates),
            "guessing_rate": {t: round(r.rate, 5) for t, r in rates.items()},
            "guessing_counts": {t: [r.successes, r.legal] for t, r in rates.items()},
            "guessing_hits": {t: [list(p) for p in r.hits] for t, r in rates.items()},
            "guessing_grid": {"step": STEP, "offset": OFFSET, "max_time": 20, "noise": None},
            "noisy_success": {t: round(v, 3) for t, v in noisy.items()},
            "noisy_model": {"collision_direction": 0.2, "collision_elasticity": 0.2, "runs": NOISY_RUNS},
        }
    )
    return meta


def easiest_rate(meta: dict[str, Any]) -> float:
    return float(np.max(list(meta["guessing_rate"].values())))
