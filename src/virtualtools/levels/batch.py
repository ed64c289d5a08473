"""Many placements on one level at once: legality in one request, simulation through
``virtualtools.world.simulate_many`` (one crossing of the process boundary per chunk)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from ..world import Level, NoiseModel, Outcome, check_many, simulate_many, simulate_no_action
from ..world.level import PLACED

Action = tuple[str, tuple[float, float]]


def legal_mask(level: Level, actions: Sequence[Action]) -> list[bool]:
    """Which placements the placement rule accepts (cheap: no physics)."""
    return [c.legal for c in check_many(level, actions)]


def simulate_batch(
    level: Level,
    actions: Sequence[Action],
    *,
    max_time: float = 20.0,
    noise: NoiseModel | None = None,
    seeds: Sequence[int] | int | None = None,
    executor: Any = None,
    progress: Callable[[int], None] | None = None,
) -> list[Outcome]:
    """Deterministic (or, with ``noise``, noisy) outcomes of ``actions``, without paths;
    ``progress(n)`` is called as each chunk of ``n`` simulations is done."""
    return simulate_many(
        level, list(actions), noise=noise, seeds=seeds, executor=executor, max_time=max_time, progress=progress
    )


def no_action_succeeds(level: Level) -> bool:
    """Whether doing nothing solves ``level``; a level whose target is the placed tool cannot be."""
    g = level.gcond
    if g is not None and (g.obj == PLACED or PLACED in (g.objlist or ())):
        return False
    return simulate_no_action(level).success


def successes(
    level: Level, actions: Sequence[Action], *, executor: Any = None, progress: Callable[[int], None] | None = None
) -> list[bool]:
    """Whether each of ``actions`` solves ``level`` (deterministic physics)."""
    return [o.success for o in simulate_batch(level, actions, executor=executor, progress=progress)]
