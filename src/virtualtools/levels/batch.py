"""Many placements on one level at once: one crossing of the process boundary per batch.

Uses ``virtualtools.world.simulate_many`` when the world package has it; until then it sends
one batch request to this process's JS worker, the same request ``simulate`` sends for one.
"""

from __future__ import annotations

from collections.abc import Sequence

from ..world import Level, Outcome, simulate_no_action
from ..world.level import PLACED
from ..world.bridge import engine
from ..world.simulate import core_options, level_key

Action = tuple[str, tuple[float, float]]
CHUNK = 400  # placements per request: keeps replies small and progress visible


def legal_mask(level: Level, actions: Sequence[Action]) -> list[bool]:
    """Which placements the placement rule accepts (cheap: no physics)."""
    key, d = level_key(level)
    out: list[bool] = []
    for i in range(0, len(actions), CHUNK):
        jobs = [{"tool": t, "pos": [float(x), float(y)]} for t, (x, y) in actions[i:i + CHUNK]]
        out += [bool(r["legal"]) for r in engine().request("legal", level_key=key, level_dict=d, jobs=jobs)["results"]]
    return out


def simulate_batch(level: Level, actions: Sequence[Action], *, max_time: float = 20.0, noise=None,
                   seeds: Sequence[int] | None = None) -> list[Outcome]:
    """Deterministic (or, with ``noise``, noisy) outcomes of ``actions``, without paths."""
    if noise is not None:
        from ..world import simulate_many  # noqa: PLC0415  (only the noisy path needs it)

        return list(simulate_many(level, list(actions), noise=noise, seeds=list(seeds) if seeds is not None else None))
    key, d = level_key(level)
    out: list[Outcome] = []
    for i in range(0, len(actions), CHUNK):
        jobs = [{"tool": t, "pos": [float(x), float(y)]} for t, (x, y) in actions[i:i + CHUNK]]
        reply = engine().request("simulate", level_key=key, level_dict=d, jobs=jobs, options=core_options(max_time, True, False))
        out += [Outcome.from_core(r, with_path=False) for r in reply["results"]]
    return out


def no_action_succeeds(level: Level) -> bool:
    """Whether doing nothing solves ``level``; a level whose target is the placed tool cannot be."""
    g = level.gcond
    if g is not None and (g.obj == PLACED or PLACED in (g.objlist or ())):
        return False
    return simulate_no_action(level).success


def successes(level: Level, actions: Sequence[Action]) -> list[bool]:
    return [o.success for o in simulate_batch(level, actions)]
