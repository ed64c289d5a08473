"""The SB3 leaderboard agent (benchmark/sb3_agent.py): its bandit env is a valid Gymnasium env,
and PPO on it learns a level-dependent order of the candidates."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("torch", reason="the SB3 agent needs torch (the ml extra)")
pytest.importorskip("stable_baselines3", reason="the SB3 agent needs stable_baselines3 (the ml extra)")


def test_the_candidate_env_passes_check_env():
    from gymnasium.utils.env_checker import check_env

    from virtualtools.benchmark.sb3_agent import candidate_env

    rewards = np.array([[0.2, np.nan, 1.0], [0.5, 0.1, np.nan]])
    env = candidate_env(np.eye(2, dtype=np.float32), rewards)
    check_env(env, skip_render_check=True)
    seen = {}
    for seed in range(20):
        obs, _ = env.reset(seed=seed)
        _, r, terminated, truncated, _ = env.step(1)
        assert terminated and not truncated
        seen[int(obs.argmax())] = r
    assert seen == {0: 0.0, 1: pytest.approx(0.1)}  # candidate 1 is illegal (NaN) on level 0: reward 0


def test_ppo_learns_which_candidate_each_level_rewards(tmp_path, monkeypatch):
    import tempfile

    from virtualtools.benchmark.sb3_agent import order, train

    # Training leaves no SB3-* folder in the temporary directory (SB3's default logger makes one).
    monkeypatch.delenv("SB3_LOGDIR", raising=False)
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))

    # Two "levels" told apart by their observation; each rewards a different candidate.
    obs = np.array([[1, 0, 0, 0], [0, 1, 0, 0]], np.float32)
    rewards = np.zeros((2, 6))
    rewards[0, 4] = rewards[1, 1] = 1.0
    rewards[0, 2] = np.nan
    model = train(obs, rewards, steps=3000, seed=0)
    assert order(model, obs[0])[0] == 4
    assert order(model, obs[1])[0] == 1
    assert list(tmp_path.glob("SB3-*")) == []


def test_the_level_observation_is_the_object_features():
    from virtualtools.benchmark.sb3_agent import MAX_OBJECTS, level_observation
    from virtualtools.envs import ToolsPlacementEnv, levels

    level = levels.generated("Shafts", 0)
    env_obs, _ = ToolsPlacementEnv(level=level).reset(seed=0)
    flat = level_observation(level)
    assert flat.shape == (env_obs["objects"].size + MAX_OBJECTS,)
    assert np.array_equal(flat[: env_obs["objects"].size], env_obs["objects"].ravel())
