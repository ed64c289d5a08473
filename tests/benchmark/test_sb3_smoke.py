"""Stable-Baselines3 smoke test: PPO on the discrete action beats the exact random baseline.

Skips unless stable_baselines3 and torch are installed (they are not dependencies of
virtualtools; an optional extra brings them). NOTE: written without those packages at hand, so
it has not yet been run; the margin below is a first guess to be checked when the extra lands.

One episode is one placement (ToolsPlacementEnv) on a bundled level with deterministic physics;
a learned deterministic policy therefore solves it in every evaluation episode or in none, and
the test asks that most of several seeds solve it, against the exact per-placement success
probability of guessing, p (the grid rate; below 0.3 on this level).
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("torch", reason="the SB3 smoke test needs torch (an optional extra)")
sb3 = pytest.importorskip("stable_baselines3", reason="the SB3 smoke test needs stable_baselines3 (an optional extra)")

LEVEL = "Bridge_A"
SEEDS = (0, 1, 2)
STEPS = 3000


@pytest.mark.slow
def test_ppo_beats_the_exact_random_baseline():
    import json

    from virtualtools.envs import DiscreteAction, ToolsPlacementEnv
    from virtualtools.envs.levels import SUITE_DIR

    rates = json.loads((SUITE_DIR / f"{LEVEL}.json").read_text())["meta"]["guessing_rate"]
    p_random = float(np.mean(list(rates.values())))
    solved = []
    for seed in SEEDS:
        env = DiscreteAction(ToolsPlacementEnv(level=LEVEL, reward="distance"), grid=20)
        model = sb3.PPO("MultiInputPolicy", env, n_steps=256, batch_size=64, seed=seed, verbose=0, device="cpu")
        model.learn(total_timesteps=STEPS)
        obs, _ = env.reset(seed=seed)
        action, _ = model.predict(obs, deterministic=True)
        _, _, _, _, info = env.step(action)
        solved.append(bool(info["legal"] and info["success"]))
        env.close()
    assert np.mean(solved) >= max(2 / 3, p_random + 0.3), (solved, p_random)
