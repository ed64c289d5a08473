"""A native batched environment: ``num_envs`` copies of :class:`ToolsPlacementEnv` on one level
whose placements of a step are simulated in one :func:`virtualtools.simulate_many` call (one
engine request, or a few on a process pool with ``executor``), instead of one process per env.

Every copy follows exactly the single environment's rules (it *is* one, stepped in two halves
around the batched simulation). An episode is one placement, so autoreset is
``AutoresetMode.SAME_STEP``: an env whose episode ended is reset within the same step, its last
observation and info are in ``infos["final_obs"]`` and ``infos["final_info"]`` (masked by
``infos["_final_obs"]``), as Gymnasium's SyncVectorEnv does in that mode.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space, concatenate, create_empty_array, iterate

from ..world.simulate import simulate_many
from .core import ToolsPlacementEnv
from .view import EnvError


class ToolsPlacementVecEnv(VectorEnv):
    """``num_envs`` placement envs on ``level``; other arguments as :class:`ToolsPlacementEnv`,
    plus ``executor`` (as :func:`virtualtools.simulate_many`: None, "pool", an int, "ray")."""

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": ["rgb_array"]}

    def __init__(self, level: Any = None, num_envs: int = 8, *, executor: Any = None, **kwargs: Any):
        if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
            raise EnvError(f"num_envs must be a positive integer, got {num_envs!r}")
        if kwargs.get("render_mode") not in (None, "rgb_array"):
            raise EnvError(f"ToolsPlacementVecEnv renders rgb_array frames only, got {kwargs['render_mode']!r}")
        first = ToolsPlacementEnv(level, **kwargs)
        if first.template is not None:
            raise EnvError("ToolsPlacementVecEnv plays one level; give a level, not a template")
        self.envs = [first] + [ToolsPlacementEnv(first.level, **kwargs) for _ in range(num_envs - 1)]
        self.num_envs = num_envs
        self.executor = executor
        self.render_mode = kwargs.get("render_mode")
        self.single_observation_space = first.observation_space
        self.single_action_space = first.action_space
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.autoreset_mode = AutoresetMode.SAME_STEP
        self._observations = create_empty_array(self.single_observation_space, num_envs)

    @property
    def level(self):
        return self.envs[0].level

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None):
        """Reset every env: ``seed`` an int (env i gets ``seed + i``), a list, or None."""
        if seed is None or isinstance(seed, int | np.integer):
            seeds = [None if seed is None else int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise EnvError(f"got {len(seeds)} seeds for {self.num_envs} envs")
        if seed is not None:
            self._np_random, self._np_random_seed = np.random.default_rng(seeds[0]), seeds[0]
        infos: dict[str, Any] = {}
        obs = []
        for i, (env, s) in enumerate(zip(self.envs, seeds)):
            o, info = env.reset(seed=s, options=options)
            obs.append(o)
            infos = self._add_info(infos, info, i)
        self._observations = concatenate(self.single_observation_space, obs, self._observations)
        return self._copy(), infos

    def step(self, actions: Any):
        """One placement per env, all simulated in one ``simulate_many`` call."""
        per_env = list(iterate(self.action_space, actions))
        prepared = [env.prepare(a) for env, a in zip(self.envs, per_env)]
        placements = [(env.view.tools[t], pos) for env, (t, pos, _) in zip(self.envs, prepared)]
        first = self.envs[0]
        seeds = [s for _, _, s in prepared] if first.noise is not None else None
        outcomes = simulate_many(
            first.level,
            placements,
            first.noise,
            seeds,
            executor=self.executor,
            path=first.wants_path,
            max_time=first.max_time,
        )
        obs, infos = [], {}
        rewards = np.zeros(self.num_envs, dtype=np.float64)
        terms = np.zeros(self.num_envs, dtype=np.bool_)
        truncs = np.zeros(self.num_envs, dtype=np.bool_)
        for i, (env, (t, pos, _), out) in enumerate(zip(self.envs, prepared, outcomes)):
            o, rewards[i], terms[i], truncs[i], info = env.apply(t, pos, out)
            if terms[i] or truncs[i]:
                infos = self._add_info(infos, {"final_obs": o, "final_info": info}, i)
                o, info = env.reset()
            obs.append(o)
            infos = self._add_info(infos, info, i)
        self._observations = concatenate(self.single_observation_space, obs, self._observations)
        return self._copy(), rewards, terms, truncs, infos

    def _copy(self) -> dict[str, np.ndarray]:
        return {k: v.copy() for k, v in self._observations.items()}

    def render(self):
        """The envs' ``rgb_array`` frames (with ``render_mode="rgb_array"``)."""
        if self.render_mode != "rgb_array":
            return None
        return tuple(env.render() for env in self.envs)

    def close_extras(self, **kwargs: Any) -> None:
        for env in getattr(self, "envs", ()):  # (also called on an env whose __init__ raised)
            env.close()
