"""The Stable-Baselines3 row: PPO choosing among the cache-ranking candidates, conditioned on the
level's object features (``vtools baseline sb3``; needs the ``ml`` extra).

Training a policy over the ``Discrete(3·G²)`` grid on the real environment costs one simulation
per step, too much for 10 folds on a small machine. This agent instead uses the cache ranking's
fixed, seeded candidate set (:func:`baselines.candidates`, ``per_tool`` per tool slot) and its
cached deterministic outcomes, so a training step is a table look-up and every outcome it sees
is a real simulation. It is a contextual bandit: one episode draws one of the fold's training
levels, the observation is that level's object-feature array (:func:`envs.features.object_features`,
flattened, mask included), the action is a candidate index, the reward the paper's normalised
reward of that candidate on that level (1 on success, else 1 - d/d0; 0 where it is illegal).

On each test level the trained policy's action probabilities for that level's observation order
the candidates, and they are tried best first, illegal ones skipped (not attempts), until one
succeeds or ``max_attempts`` are made, as the cache ranking does. Unlike the ranking, the order
depends on the level. No simulation is imagined (``simulations`` = 0); the training cost is
``steps`` look-ups per fold.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..errors import VirtualToolsError
from .baselines import MAX_ATTEMPTS, PER_TOOL, candidates, chosen_folds, outcomes
from .scoring import COLUMNS
from .setups import Setups

STEPS = 20_000
MAX_OBJECTS = 32  # the environments' default object rows


class SB3Missing(VirtualToolsError, ImportError):
    """stable_baselines3 or torch is not installed."""


def _import_sb3() -> Any:
    try:
        import stable_baselines3
        import torch
    except ImportError as e:
        raise SB3Missing(f"the sb3 baseline needs the ml extra (stable-baselines3 and torch): {e}") from None
    torch.set_num_threads(1)  # tiny networks; the machine may be shared
    return stable_baselines3


def level_observation(level: Any, max_objects: int = MAX_OBJECTS) -> np.ndarray:
    """The agent's observation of ``level``: its object features and mask, flattened (float32)."""
    from ..envs.features import object_features

    feats, mask = object_features(level, max_objects)
    return np.concatenate([feats.ravel(), mask.astype(np.float32)]).astype(np.float32)


def candidate_env(observations: np.ndarray, rewards: np.ndarray) -> Any:
    """The training bandit over levels ``observations`` (n, D) and candidate ``rewards`` (n, K),
    NaN where a candidate is illegal (reward 0)."""
    import gymnasium as gym
    from gymnasium import spaces

    obs = np.asarray(observations, np.float32)
    rew = np.where(np.isfinite(rewards), rewards, 0.0).astype(np.float32)

    class CandidateEnv(gym.Env):
        observation_space = spaces.Box(-np.inf, np.inf, (obs.shape[1],), np.float32)
        action_space = spaces.Discrete(rew.shape[1])

        def reset(self, *, seed=None, options=None):
            super().reset(seed=seed)
            self.k = int(self.np_random.integers(len(obs)))
            return obs[self.k].copy(), {}

        def step(self, action):
            return obs[self.k].copy(), float(rew[self.k, int(action)]), True, False, {}

    return CandidateEnv()


PPO = {"n_steps": 512, "batch_size": 128, "ent_coef": 0.01}  # SB3's defaults otherwise


def train(observations: np.ndarray, rewards: np.ndarray, *, steps: int = STEPS, seed: int = 0) -> Any:
    """PPO trained on the bandit of :func:`candidate_env` for ``steps`` steps (deterministic
    torch: one thread, so a training depends only on its seed on a given machine)."""
    sb3 = _import_sb3()
    from ..agents.dqn import deterministic_torch

    env = candidate_env(observations, rewards)
    with deterministic_torch():
        model = sb3.PPO("MlpPolicy", env, **PPO, seed=seed, verbose=0, device="cpu")
        # SB3's default logger makes a folder in the system's temporary directory at every
        # learn(), even with verbose=0 and nothing to write: a logger without outputs makes none.
        from stable_baselines3.common.logger import Logger

        model.set_logger(Logger(folder=None, output_formats=[]))
        model.learn(total_timesteps=steps)
    return model


def order(model: Any, observation: np.ndarray) -> np.ndarray:
    """Candidate indices by the policy's probability for ``observation``, best first (ties in
    candidate order)."""
    import torch

    from ..agents.dqn import deterministic_torch

    with deterministic_torch(), torch.no_grad():
        obs, _ = model.policy.obs_to_tensor(observation)
        probs = model.policy.get_distribution(obs).distribution.probs[0].cpu().numpy()
    return np.argsort(-probs, kind="stable")


def sb3_log(
    setups: Setups,
    setup: str,
    *,
    per_tool: int = PER_TOOL,
    seed: int = 0,
    steps: int = STEPS,
    max_attempts: int = MAX_ATTEMPTS,
    people_levels: str | Path | None = None,
    executor: Any = None,
    progress: Callable[[str], None] | None = None,
    folds: Sequence[int] | None = None,
) -> pd.DataFrame:
    """The SB3 agent's attempt log on every fold of ``setup`` (``COLUMNS``): one PPO model per
    fold, trained on the fold's training levels with seed ``seed + fold``."""
    _import_sb3()
    chosen = chosen_folds(setups, setup, folds)
    names: dict[str, None] = {}
    for f in chosen:
        names.update(dict.fromkeys(f.train + f.test))
    table = {}
    for name in names:
        level = setups.level(name, people_levels)
        table[name] = (level.tool_order, level_observation(level), outcomes(level, per_tool, seed, executor))
    slots, pts = candidates(per_tool, seed)
    rows = []
    for f in chosen:
        model = train(
            np.array([table[n][1] for n in f.train]),
            np.array([table[n][2]["reward"] for n in f.train]),
            steps=steps,
            seed=seed + f.index,
        )
        for name in f.test:
            tools, obs, o = table[name]
            attempt = 0
            for k in order(model, obs):
                legal = bool(o["legal"][k])
                attempt += legal
                outcome = "illegal" if not legal else "success" if o["success"][k] else "failure"
                rows.append((setup, f.index, name, attempt if legal else 0, tools[int(slots[k])],
                             float(pts[k, 0]), float(pts[k, 1]), outcome, 0))  # fmt: skip
                if outcome == "success" or attempt >= max_attempts:
                    break
        if progress:
            progress(f"fold {f.index}: trained and played")
    log = pd.DataFrame(rows, columns=list(COLUMNS))
    log.attrs["config"] = {"per_tool": per_tool, "steps": steps, "max_attempts": max_attempts, "algorithm": "PPO",
                           **PPO, "training_seed": "seed + fold"}  # fmt: skip
    log.attrs["notes"] = [
        f"note: sb3 = PPO over the {3 * per_tool} cache candidates (seed {seed}), {steps} steps per fold, "
        "observation = object features"
    ]
    return log
