"""Agents of one's own on the benchmark: the interface, loading ``module:Class``, and playing.

An agent is any class with this interface (only ``act`` is required)::

    class MyAgent:
        def __init__(self, **config): ...                 # vtools baseline --config's JSON object
        def wrap(self, env): return env                   # e.g. DiscreteAction(env, grid=30)
        def train(self, fold, make_env): ...              # once per fold, before its test levels;
                                                          # make_env(name) -> a training level's env
        def begin(self, level, seed): ...                 # at the start of each run
        def act(self, observation, info): return action   # info: reset's, then the last step's

It plays each test level of each fold through :class:`~.protocol.Evaluation`'s protocol
environments (10 legal attempts, illegal placements free), so its log verifies and it is scored
on the same terms as every other row. ``vtools baseline module:Class`` (or ``path/to/file.py:Class``)
plays it. :class:`RandomAgent` is the reference: guessing with replacement through the
environment, whose expected scores are the exact random row's.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import VirtualToolsError
from .protocol import Evaluation

GUESSING_STEP = 20  # px: the exact random row's grid (cell centres 10, 30, ..., 590)


class SubmissionError(VirtualToolsError, ValueError):
    """An agent given as ``module:Class`` cannot be loaded or does not have the interface."""


def load_agent(spec: str, config: dict[str, Any] | None = None) -> Any:
    """The agent ``spec`` = ``module:Class`` or ``file.py:Class``, made with ``config``."""
    where, sep, name = spec.rpartition(":")
    if not sep or not where or not name.isidentifier():
        raise SubmissionError(f"an agent is given as module:Class or path/to/file.py:Class, got {spec!r}")
    try:
        if where.endswith(".py"):
            path = Path(where)
            if not path.is_file():
                raise SubmissionError(f"{spec}: no such file {where}")
            mod_name = f"vtools_submission_{abs(hash(str(path.resolve())))}"
            spec_ = importlib.util.spec_from_file_location(mod_name, path)
            module = importlib.util.module_from_spec(spec_)
            sys.modules[mod_name] = module
            spec_.loader.exec_module(module)
        else:
            module = importlib.import_module(where)
    except SubmissionError:
        raise
    except Exception as e:  # the user's module failed to import: say which and why
        raise SubmissionError(f"{spec}: importing {where} failed: {type(e).__name__}: {e}") from None
    cls = getattr(module, name, None)
    if cls is None:
        raise SubmissionError(f"{spec}: {where} has no {name!r}")
    try:
        agent = cls(**(config or {}))
    except TypeError as e:
        raise SubmissionError(f"{spec}: {name}(**config) failed: {e}") from None
    if not callable(getattr(agent, "act", None)):
        raise SubmissionError(f"{spec}: {name} has no act(observation, info) method (docs/leaderboard.md)")
    return agent


def play(agent: Any, evaluation: Evaluation, progress: Callable[[str], None] | None = None) -> Path:
    """Play ``agent`` on every fold of ``evaluation``; the log written."""
    wrap = getattr(agent, "wrap", None)
    for fold in evaluation.folds():
        if callable(getattr(agent, "train", None)):
            agent.train(fold, lambda name, _f=fold, **kw: evaluation.train_env(_f, name, **kw))
        for env in evaluation.test_envs(fold):
            played = wrap(env) if callable(wrap) else env
            if callable(getattr(agent, "begin", None)):
                agent.begin(env.level_name, env.run_seed)
            obs, info = played.reset()
            done = False
            while not done:
                obs, _, terminated, truncated, info = played.step(agent.act(obs, info))
                done = terminated or truncated
            played.close()
        if progress:
            progress(f"fold {fold.index}: played")
    return evaluation.save()


class RandomAgent:
    """Guessing with replacement, through the environment: each attempt picks a tool uniformly,
    then uniform points of the ``step``-px grid (cell centres) for that tool until one is legal
    (illegal placements are free), independently of earlier attempts. Its expected scores are
    the exact random row's (``agents.guessing.tool_rates`` on the same grid)."""

    def __init__(self, step: int = GUESSING_STEP):
        if isinstance(step, bool) or not isinstance(step, int) or not 1 <= step <= 600:
            raise SubmissionError(f"step is a whole number of px in [1, 600], got {step!r}")
        self.step = step
        self.rng = np.random.default_rng(0)
        self.tool: int | None = None

    def begin(self, level: str, seed: int) -> None:
        self.rng, self.tool = np.random.default_rng(seed), None

    def act(self, observation: Any, info: dict[str, Any]) -> dict[str, Any]:
        if self.tool is None or info.get("legal", True):  # a new attempt: a new tool
            self.tool = int(self.rng.integers(3))
        n = 600 // self.step
        i, j = self.rng.integers(n, size=2)
        half = self.step / 2
        return {"tool": self.tool, "position": (half + self.step * int(i), half + self.step * int(j))}
