"""Stable-Baselines3 smoke test: PPO on the discrete action beats the exact random baseline.

Skips unless stable_baselines3 and torch are installed (the ``ml`` extra brings them).

One episode is one placement (ToolsPlacementEnv) on one instance of a generator template
(Shafts, seed 0) with deterministic physics, the action ``Discrete(3 * 20²)`` and the paper's
min-distance reward. A learned deterministic policy therefore solves it in every evaluation
episode or in none. The exact random baseline solves one legal placement with probability p,
the mean over tools of the exact grid rate (about 0.10 on this instance). The test asks that at
least 4 of 5 independently seeded runs solve it: guessing would do that with probability
P(Binomial(5, p) >= 4), about 5e-4 here, which the test checks too, so the margin is measured.

Only the ``objects`` key of the observation is kept: on a single level it never changes, and
the CNN that SB3 puts on the image would only cost time. About 1.5-2.5 min on the shared
2-core machine (about 40 s of CPU in the test process).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

torch = pytest.importorskip("torch", reason="the SB3 smoke test needs torch (the ml extra)")
sb3 = pytest.importorskip("stable_baselines3", reason="the SB3 smoke test needs stable_baselines3 (the ml extra)")

TEMPLATE, INSTANCE = "Shafts", 0
SEEDS = (0, 1, 2, 3, 4)
STEPS = 3000
NEED = 4  # of len(SEEDS) runs solved


@pytest.mark.slow
def test_ppo_beats_the_exact_random_baseline():
    from gymnasium.wrappers import FilterObservation

    from virtualtools.benchmark.baselines import guessing_rate
    from virtualtools.envs import DiscreteAction, ToolsPlacementEnv, levels

    torch.set_num_threads(1)  # the machine is shared; the networks are tiny
    level = levels.generated(TEMPLATE, INSTANCE)
    p_random = float(np.mean(list(guessing_rate(level).values())))
    solved = []
    for seed in SEEDS:
        env = DiscreteAction(FilterObservation(ToolsPlacementEnv(level=level, reward="distance"), ["objects"]), grid=20)
        model = sb3.PPO("MultiInputPolicy", env, n_steps=256, batch_size=64, seed=seed, verbose=0, device="cpu")
        model.learn(total_timesteps=STEPS)
        obs, _ = env.reset(seed=seed)
        action, _ = model.predict(obs, deterministic=True)
        _, _, terminated, _, info = env.step(action)
        solved.append(bool(info["legal"] and info["success"] and terminated))
        env.close()
    # Guessing (one legal placement per run) reaches NEED solved runs with this probability.
    p_chance = float(stats.binom.sf(NEED - 1, len(SEEDS), p_random))
    assert 0 < p_random < 0.3, p_random  # the instance is neither trivial nor unsolvable
    assert p_chance < 0.01, (p_random, p_chance)
    assert sum(solved) >= NEED, (solved, p_random)
