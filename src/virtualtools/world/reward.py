"""The paper's reward (S2.3.2): the normalised minimum distance of the target(s) to the goal.

    r(a) = 1                                    if a succeeds
    r(a) = 1 - d(path_a) / d(path_no_action)    otherwise

d is the minimum over the path samples (every 0.1 world-s, the initial state included) of the
distance of the target (for ManyInGoal, the nearest listed object) to the goal
(ORIGINAL-SEMANTICS §10). Both paths come from the same simulator: for a noisy simulator the
baseline is the mean over seeded noisy no-action runs. r can be negative when an action pushes
the target away.
"""

from __future__ import annotations

import math
import numbers
from functools import lru_cache

from ..errors import PlacementError
from ..portable import seq_sum
from .level import Level
from .noise import NoiseModel
from .outcome import Outcome


def baseline_distance(level: Level, noise: NoiseModel | None = None, *, runs: int = 4, seed: int = 0) -> float:
    """d(path_no_action): deterministic, or the mean over ``runs`` seeded noisy runs. Cached per
    level content and noise setting."""
    if noise is not None and not isinstance(noise, NoiseModel):
        raise PlacementError(f"noise must be a NoiseModel or None, got {noise!r}")
    if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
        raise PlacementError(f"runs must be a positive integer, got {runs!r}")
    key = level.content_hash()
    noise = None if noise is None or noise.is_zero else noise
    return _baseline(key, level, noise, runs if noise else 1, seed)


@lru_cache(maxsize=1024)
def _baseline_cached(key: str, noise: NoiseModel | None, runs: int, seed: int, level_ref: _LevelRef) -> float:
    from .simulate import simulate_many

    level = level_ref.level
    actions = [(None, (0.0, 0.0))] * runs
    outs = simulate_many(level, actions, noise, seeds=seed if noise else None)
    return seq_sum(o.min_distance for o in outs) / len(outs)  # not sum(): 3.12 compensates it


class _LevelRef:
    """Carries the level into the cache without making it part of the key (the hash is)."""

    def __init__(self, level: Level, key: str):
        self.level, self.key = level, key

    def __hash__(self) -> int:
        return hash(self.key)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, _LevelRef) and other.key == self.key


def _baseline(key: str, level: Level, noise: NoiseModel | None, runs: int, seed: int) -> float:
    return _baseline_cached(key, noise, runs, seed, _LevelRef(level, key))


def reward(level: Level, outcome: Outcome, baseline: float | None = None, *, noise: NoiseModel | None = None) -> float:
    """The normalised reward of ``outcome``; ``baseline`` defaults to the cached no-action
    distance under ``noise``. An illegal placement scores 0 (it changes nothing). A level whose
    no-action run already touches the goal (baseline 0) gives 1 for success and 0 otherwise."""
    if not isinstance(outcome, Outcome):
        raise PlacementError(f"reward needs an Outcome, got {outcome!r}")
    if not outcome.legal:
        return 0.0
    if outcome.success:
        return 1.0
    if baseline is None:
        d0 = baseline_distance(level, noise)
    elif isinstance(baseline, bool) or not isinstance(baseline, numbers.Real) or not float(baseline) >= 0:
        raise PlacementError(f"baseline is a distance >= 0 (px), got {baseline!r}")
    else:
        d0 = float(baseline)
    if not math.isfinite(d0) or d0 <= 0:
        return 0.0
    return 1.0 - outcome.min_distance / d0
