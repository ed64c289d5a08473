"""Certifying a designed level: its exact guessing rates, a robust solution per solvable tool,
a few certified failures, and the ``meta`` record the bundled files carry.

A certified solution succeeds at its point and at all eight points ±2 px around it
(deterministic), and under the paper's collision noise it succeeds in at least 70% of 40 runs
(seeds 0..39, which also pick the best candidate) and then in at least 80% of 100 runs on fresh
seeds (100..199). The selection runs alone overrate the winner (it is the best of many
candidates); the confirmation runs are an unbiased estimate, and their margin over the issue's
60%-of-20 rule lets the tests check that rule out of sample, on seeds 1000..1019, and pass.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..world import Level, NoiseModel
from ..world.versions import engine_info
from .batch import legal_mask, no_action_succeeds, simulate_batch, successes
from .build import DegenerateLevel
from .grid_rate import OFFSET, STEP, GridRate, grid, guessing_rates

PAPER_NOISE = NoiseModel.paper()  # collision direction 0.2, elasticity 0.2
NOISY_SEEDS = tuple(range(40))  # certification seeds; the tests use others (TEST_SEEDS)
NOISY_MIN = 0.7
CONFIRM_SEEDS = tuple(range(100, 200))  # fresh seeds: the chosen candidate's unbiased noisy rate
CONFIRM_MIN = 0.8
TEST_SEEDS = tuple(range(1000, 1020))
TEST_MIN = 0.6  # the rule: at least 60% of 20 noisy runs
JITTER = [(dx, dy) for dx in (-2, 0, 2) for dy in (-2, 0, 2) if (dx, dy) != (0, 0)]
RATE_RANGE = (0.005, 0.30)  # the easiest tool's guessing rate


def noisy_success(
    level: Level, tool: str, pos: tuple[float, float], seeds: tuple[int, ...] = NOISY_SEEDS, executor: Any = None
) -> float:
    """Share of noisy runs (one per seed, the paper's noise) in which the placement succeeds."""
    outs = simulate_batch(level, [(tool, pos)] * len(seeds), noise=PAPER_NOISE, seeds=list(seeds), executor=executor)
    return sum(o.success for o in outs) / len(seeds)


def _robust(level: Level, tool: str, p: tuple[float, float]) -> bool:
    around = [(tool, (p[0] + dx, p[1] + dy)) for dx, dy in [(0, 0), *JITTER]]
    return all(legal_mask(level, around)) and all(successes(level, around))


def robust_solution(
    level: Level, rate: GridRate, tries: int = 12, executor: Any = None
) -> list[tuple[tuple[float, float], float]]:
    """Of the ``tries`` grid hits with the most neighbouring hits, the one robust to ±2 px with
    the highest noisy success rate (a rate of 0.9 or more ends the search early). If none
    reaches ``NOISY_MIN``, points 4 and 8 px around the two best are tried as well: a certified
    solution need not lie on the grid. Returns the robust candidates, best noisy rate first."""
    hits = set(rate.hits)

    def support(p):
        return sum((p[0] + dx * STEP, p[1] + dy * STEP) in hits for dx in (-1, 0, 1) for dy in (-1, 0, 1))

    scored: list[tuple[float, tuple[float, float]]] = []
    for p in sorted(hits, key=lambda p: (-support(p), p))[:tries]:
        if not _robust(level, rate.tool, p):
            continue
        scored.append((noisy_success(level, rate.tool, p, executor=executor), p))
        if scored[-1][0] >= 0.9:
            break
    if not scored or max(scored)[0] < NOISY_MIN:
        seeds = [p for _, p in sorted(scored, reverse=True)[:2]] or sorted(hits, key=lambda p: (-support(p), p))[:2]
        for c in seeds:
            for dx, dy in [(dx, dy) for dx in (-8, -4, 0, 4, 8) for dy in (-8, -4, 0, 4, 8) if dx or dy]:
                p = (c[0] + dx, c[1] + dy)
                if _robust(level, rate.tool, p):
                    scored.append((noisy_success(level, rate.tool, p, executor=executor), p))
    return [(p, noisy) for noisy, p in sorted(scored, reverse=True)]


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
    meta: dict[str, Any] = {"concept": concept, "category": category}
    if pair:
        meta["pair"] = pair
    meta.update(noisy_solutions(level, rates, executor=executor))
    meta.update(
        {
            "failures": certified_failures(level, rates),
            "guessing_rate": {t: round(r.rate, 5) for t, r in rates.items()},
            "guessing_counts": {t: [r.successes, r.legal] for t, r in rates.items()},
            "guessing_hits": {t: [list(p) for p in r.hits] for t, r in rates.items()},
            "guessing_grid": {"step": STEP, "offset": OFFSET, "max_time": 20, "noise": None},
            "engine": engine_info(),
        }
    )
    return meta


def noisy_solutions(level: Level, rates: dict[str, GridRate], *, executor: Any = None) -> dict[str, Any]:
    """The ``solutions``, ``fragile_solutions``, ``noisy_success`` and ``noisy_model`` entries of
    ``meta``; raises DegenerateLevel if no tool has a certified solution."""
    solutions, fragile, noisy, confirmed = [], [], {}, {}
    for tool, r in rates.items():
        found = robust_solution(level, r, executor=executor) if r.hits else []
        chosen = None
        for p, rate in [c for c in found if c[1] >= NOISY_MIN][:3]:
            check = noisy_success(level, tool, p, CONFIRM_SEEDS, executor=executor)
            if check >= CONFIRM_MIN:
                chosen = (p, rate, check)
                break
        if chosen:
            solutions.append({"tool": tool, "position": list(chosen[0])})
            noisy[tool], confirmed[tool] = round(chosen[1], 3), round(chosen[2], 3)
        elif found:
            # A solution that fails under people's noise is kept apart: it is not certified.
            fragile.append({"tool": tool, "position": list(found[0][0])})
            noisy[tool] = round(found[0][1], 3)
    if not solutions:
        raise DegenerateLevel("no-robust-solution", level.name or "")
    model = {"collision_direction": 0.2, "collision_elasticity": 0.2, "runs": len(NOISY_SEEDS)}
    model.update(seeds=[NOISY_SEEDS[0], NOISY_SEEDS[-1]], min_rate=NOISY_MIN)
    model.update(confirm_runs=len(CONFIRM_SEEDS), confirm_seeds=[CONFIRM_SEEDS[0], CONFIRM_SEEDS[-1]])
    model.update(confirm_min_rate=CONFIRM_MIN)
    return {
        "solutions": solutions,
        "fragile_solutions": fragile,
        "noisy_success": noisy,
        "noisy_confirmed": confirmed,
        "noisy_model": model,
    }


def stored_rates(meta: dict[str, Any]) -> dict[str, GridRate]:
    """The guessing-grid results a bundled level stores, as :class:`GridRate` objects."""
    return {
        t: GridRate(t, legal, won, tuple(tuple(p) for p in meta["guessing_hits"][t]))
        for t, (won, legal) in meta["guessing_counts"].items()
    }


def recertify_noise(level: Level, meta: dict[str, Any], *, executor: Any = None) -> dict[str, Any]:
    """``meta`` with its noisy certification redone from the stored grid hits (no grid rerun)."""
    out = {
        k: v for k, v in meta.items() if k not in ("solutions", "fragile_solutions", "noisy_success", "noisy_confirmed")
    }
    new = noisy_solutions(level, stored_rates(meta), executor=executor)
    new["engine"] = engine_info()  # the noisy part was redone on this engine
    keys = list(meta)
    merged = {**out, **new}
    return {k: merged[k] for k in keys if k in merged} | {k: v for k, v in merged.items() if k not in keys}


def easiest_rate(meta: dict[str, Any]) -> float:
    return float(np.max(list(meta["guessing_rate"].values())))
