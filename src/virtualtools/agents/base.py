"""What every agent shares: the attempt record, the environment it acts in, and seeding.

An agent is given a level and plays up to ``max_attempts`` placements in an
:class:`Environment`; after each placement it observes the real, deterministic outcome,
path included. A run is a pure function of (agent configuration, level, seed): all randomness
comes from one ``numpy.random.Generator`` made from the seed, and the seeds of noisy
simulations are drawn from that generator, so any executor reproduces a run bit for bit.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ..errors import VirtualToolsError
from ..world import Level, Outcome, reward, simulate

MAX_ATTEMPTS = 10  # the experiment's limit on placements per level (paper §2)
SEED_LIMIT = 2**32


class AgentError(VirtualToolsError, ValueError):
    """A level an agent cannot play, or an agent configuration that is not valid."""


@dataclass(frozen=True)
class Attempt:
    """One placement in the world: what was placed, what happened, and the thinking it took."""

    tool: str
    position: tuple[float, float]
    success: bool
    reward: float  # the normalised reward of the real outcome (S2.3.2)
    simulations: int  # imagined (noisy) simulations the agent had run before this placement


class Environment:
    """The real game: deterministic outcomes, the path observed, at most ``max_attempts``."""

    def __init__(self, level: Level, max_attempts: int = MAX_ATTEMPTS):
        if not isinstance(max_attempts, int) or max_attempts < 1:
            raise AgentError(f"max_attempts must be a positive integer, got {max_attempts!r}")
        self.level = level
        self.max_attempts = max_attempts
        self.attempts: list[Attempt] = []

    @property
    def done(self) -> bool:
        """Solved, or out of attempts."""
        return len(self.attempts) >= self.max_attempts or any(a.success for a in self.attempts)

    def act(self, tool: str, position: tuple[float, float], simulations: int = 0) -> tuple[Outcome, float]:
        """Place ``tool`` at ``position`` for real; returns the outcome (with its path) and reward."""
        if self.done:
            raise AgentError(f"the run on {self.level.name!r} is over; no more placements")
        pos = (float(position[0]), float(position[1]))
        out = simulate(self.level, tool, pos, path=True)
        r = reward(self.level, out)
        self.attempts.append(Attempt(tool, pos, bool(out.success), float(r), int(simulations)))
        return out, r


class Agent(Protocol):
    """Anything that plays a level in an environment with a generator."""

    def play(self, env: Environment, rng: np.random.Generator) -> None: ...


def run_seed(base_seed: int, level_name: str, run_index: int) -> int:
    """The seed of one run: a stable function of the sweep's seed, the level's name and the run's
    index (crc32, not ``hash``, so it is the same in every process)."""
    ss = np.random.SeedSequence([int(base_seed), zlib.crc32(level_name.encode()), int(run_index)])
    return int(ss.generate_state(1, dtype=np.uint32)[0])


def play(agent: Agent, level: Level, seed: int, max_attempts: int = MAX_ATTEMPTS) -> list[Attempt]:
    """One run of ``agent`` on ``level`` from ``seed``: the attempts it made."""
    env = Environment(level, max_attempts)
    agent.play(env, np.random.default_rng(seed))
    return list(env.attempts)


def sim_seeds(rng: np.random.Generator, n: int) -> list[int]:
    """Seeds for ``n`` noisy simulations, drawn from the run's generator."""
    return [int(s) for s in rng.integers(0, SEED_LIMIT, size=n, dtype=np.uint64)]
