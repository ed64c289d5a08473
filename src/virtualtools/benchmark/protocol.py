"""Playing a setup through Gymnasium exactly as the benchmark counts it, into a verified log.

The protocol (docs/leaderboard.md, "Playing through Gymnasium"): each run of a test level is
one episode of :class:`~virtualtools.envs.ToolsAttemptsEnv` with

* at most ``MAX_ATTEMPTS`` = 10 legal placements, ending at the first success;
* illegal placements free: they are not attempts, and only ``MAX_ILLEGAL`` = 1000 of them *in
  a row* end a run early (its missing attempts then count as failures);
* deterministic physics (``noise=None``) and the game's 20 s of world time.

Everything else about the environment (observation sizes, history, reward shaping, rendering)
is the agent's choice: it changes what the agent sees, not how it is scored. Each step is
written to an :class:`~virtualtools.benchmark.AttemptLog` with the engine's own outcome, so the
log verifies. ``ProtocolEnv`` is the per-run environment; :class:`Evaluation` hands them out
fold by fold, seeds them and scores the log.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym

from ..agents.base import run_seed
from ..envs import ToolsAttemptsEnv
from ..envs.view import EnvError
from .logs import AttemptLog
from .setups import Fold, Setups, load_setups

MAX_ATTEMPTS = 10
MAX_ILLEGAL = 1000
FIXED = {"max_attempts": MAX_ATTEMPTS, "max_illegal": MAX_ILLEGAL, "noise": None, "max_time": 20.0}
FREE = ("history", "reward", "image_size", "tool_image_size", "max_objects", "trajectory_summary", "info_paths",
        "render_mode", "render_size")  # fmt: skip


def checked_options(options: dict[str, Any] | None) -> dict[str, Any]:
    """The agent's environment options, checked: only those that do not change the counting."""
    options = dict(options or {})
    fixed = sorted(k for k in options if k in FIXED)
    if fixed:
        raise EnvError(f"the protocol fixes {fixed} ({', '.join(f'{k}={FIXED[k]!r}' for k in fixed)}); "
                       f"an agent may set only {list(FREE)}")  # fmt: skip
    unknown = sorted(set(options) - set(FREE))
    if unknown:
        raise EnvError(f"unknown environment option(s) {unknown}; an agent may set {list(FREE)}")
    return options


class ProtocolEnv(gym.Wrapper):
    """One run of one test level, played as the protocol counts it: every step goes to ``log``.

    It is one episode: the first ``reset`` is seeded with the run's seed (a seed passed to it
    is refused, so a run cannot be replayed until it succeeds), a second reset is refused.
    An agent that imagines simulations reports them with :meth:`report_simulations`; they are
    added to its next placement's row."""

    def __init__(self, env: ToolsAttemptsEnv, *, log: AttemptLog, fold: int, level: str, run: int, seed: int):
        super().__init__(env)
        self.log, self.fold, self.level_name, self.run, self.run_seed = log, fold, level, run, seed
        self._started = False
        self._simulations = 0

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        if seed is not None:
            raise EnvError(f"{self.level_name} run {self.run}: the protocol seeds the run ({self.run_seed}); "
                           "reset() takes no seed")  # fmt: skip
        if self._started:
            raise EnvError(f"{self.level_name} run {self.run}: a protocol run is one episode; it was reset already")
        self._started = True
        obs, info = self.env.reset(seed=self.run_seed, options=options)
        info["run"] = self.run
        return obs, info

    def step(self, action: Any):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.log.add_step(self.fold, self.level_name, info, simulations=self._simulations, run=self.run)
        self._simulations = 0
        return obs, reward, terminated, truncated, info

    def report_simulations(self, n: int) -> None:
        """Count ``n`` imagined simulations as compute, on the next placement's row."""
        if isinstance(n, bool) or not isinstance(n, int) or n < 0:
            raise EnvError(f"report_simulations takes a count >= 0, got {n!r}")
        self._simulations += n


class Evaluation:
    """A setup played through environments as the protocol counts it.

    Args:
        setup: a setup name (``within_template``, ``cross_template``, ``generated_to_people``).
        log: where the attempt log is written.
        levels_dir: the folder of the levels with people's data (``generated_to_people``).
        runs: runs per test level and fold.
        seed: the runs' seed; run r of level L in fold f is seeded ``run_seed(seed, "f/L", r)``,
            as the package's agents are in ``vtools baseline``.
        env_options: options of the environments that do not change the counting (``FREE``).
        folds: the folds to play (default all; a subset needs ``partial`` when scoring).
    """

    def __init__(
        self,
        setup: str,
        log: str | Path,
        *,
        levels_dir: str | Path | None = None,
        runs: int = 1,
        seed: int = 0,
        env_options: dict[str, Any] | None = None,
        folds: Sequence[int] | None = None,
        setups: Setups | None = None,
    ):
        if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
            raise EnvError(f"runs must be an integer >= 1, got {runs!r}")
        self.setups = setups or load_setups()
        self.setup, self.levels_dir, self.runs, self.seed = setup, levels_dir, runs, int(seed)
        self.options = checked_options(env_options)
        chosen = self.setups.setup(setup)
        if folds is not None:
            chosen = tuple(self.setups.fold(setup, int(i)) for i in folds)
        self._folds = chosen
        self.log = AttemptLog(log, setup)

    def folds(self) -> tuple[Fold, ...]:
        """The folds to play, in order."""
        return self._folds

    def train_env(self, fold: Fold, name: str, **options: Any) -> ToolsAttemptsEnv:
        """An environment of training level ``name`` of ``fold`` (any settings: training is the
        agent's business); a test level of the fold is refused."""
        if name not in fold.train:
            raise EnvError(f"{name!r} is not a training level of {fold.setup} fold {fold.index}")
        return ToolsAttemptsEnv(level=self.setups.level(name, self.levels_dir), **options)

    def test_envs(self, fold: Fold) -> Iterator[ProtocolEnv]:
        """The protocol environments of ``fold``: each test level, each run, in order."""
        for name in fold.test:
            level = self.setups.level(name, self.levels_dir)
            for r in range(self.runs):
                env = ToolsAttemptsEnv(level=level, **FIXED, **self.options)
                seed = run_seed(self.seed, f"{fold.index}/{name}", r)
                yield ProtocolEnv(env, log=self.log, fold=fold.index, level=name, run=r, seed=seed)

    def save(self) -> Path:
        """Write the log."""
        return self.log.save()

    def score(self, *, people: str | Path | None = None, executor: Any = None) -> Any:
        """Save and score the log (verified with the engine; partial if not every fold was played)."""
        from .scoring import score_log

        path = self.save()
        partial = len(self._folds) < len(self.setups.setup(self.setup))
        return score_log(path, self.setups, self.setup, people=people, partial=partial, levels=self.levels_dir,
                         executor=executor)  # fmt: skip
