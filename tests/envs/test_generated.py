"""The generator ids (v1): reset(seed=k) plays the setups' <Template>_k, num_levels and
start_level restrict the instances as Procgen's do, instance_seed plays one exactly, and an
instance that does not generate is an EnvError naming the template and the seed."""

from __future__ import annotations

from collections import Counter

import gymnasium as gym
import numpy as np
import pytest

from virtualtools.envs import EnvError, ToolsAttemptsEnv
from virtualtools.envs import levels as env_levels
from virtualtools.levels.generators import GenerationFailed


@pytest.mark.parametrize("template", ["Basic", "Delivery"])
def test_a_seeded_reset_plays_the_instance_the_setups_call_template_k(template):
    from virtualtools.benchmark import load_setups

    setups = load_setups()
    env = gym.make(f"VirtualTools/Gen-{template}-Attempts-v1")
    _, info = env.reset(seed=3)
    level = env.unwrapped.level
    assert info == {"level": f"{template}_3", "instance_seed": 3} and level.name == f"{template}_3"
    assert level.content_hash() == setups.generated[f"{template}_3"]["content_hash"]
    assert level.content_hash() == env_levels.generated(template, 3).content_hash()
    assert level.content_hash() == setups.level(f"{template}_3").content_hash()


def test_a_reset_without_a_seed_draws_the_next_instance_from_np_random():
    a, b = ToolsAttemptsEnv(template="Basic"), ToolsAttemptsEnv(template="Basic")
    a.reset(seed=5)
    b.reset(seed=5)
    _, ia = a.reset()
    _, ib = b.reset()
    assert ia == ib and ia["instance_seed"] != 5  # the draw follows the seeded np_random


def test_num_levels_and_start_level_bound_the_instances():
    env = ToolsAttemptsEnv(template="Basic", num_levels=3, start_level=4)
    for seed, instance in [(0, 4), (1, 5), (2, 6), (3, 4), (7, 5), (11, 6)]:
        _, info = env.reset(seed=seed)
        assert info["instance_seed"] == instance and info["level"] == f"Basic_{instance}"
    env.reset(seed=0)
    drawn = Counter(env.reset()[1]["instance_seed"] for _ in range(30))
    assert set(drawn) == {4, 5, 6}  # uniform over start_level .. start_level + num_levels - 1
    _, info = env.reset(seed=0, options={"instance_seed": 9})  # exactly instance 9, out of range or not
    assert info["instance_seed"] == 9


def test_start_level_without_num_levels_shifts_the_seeded_instances():
    env = ToolsAttemptsEnv(template="Basic", start_level=2)
    assert env.reset(seed=1)[1]["instance_seed"] == 3
    env.reset(seed=0)
    assert env.reset()[1]["instance_seed"] >= 2


@pytest.mark.parametrize(
    "kwargs",
    [{"num_levels": -1}, {"num_levels": 1.5}, {"num_levels": True}, {"start_level": -3}, {"start_level": "0"}],
)
def test_bad_num_levels_or_start_level_raise(kwargs):
    with pytest.raises(EnvError, match=next(iter(kwargs))):
        ToolsAttemptsEnv(template="Basic", **kwargs)


def test_num_levels_needs_a_template():
    with pytest.raises(EnvError, match="template"):
        ToolsAttemptsEnv("Ledge", num_levels=5)
    with pytest.raises(EnvError, match="template"):
        gym.make("VirtualTools/Ledge-Attempts-v0", start_level=5)


def _failing(bad: set[int]):
    real = env_levels.generated

    def generated(template: str, seed: int):
        if seed in bad:
            raise GenerationFailed(template, seed, Counter({"too-hard": 60}))
        return real(template, seed)

    return generated


def test_a_seed_that_does_not_generate_is_an_env_error_naming_template_and_seed(monkeypatch):
    monkeypatch.setattr(env_levels, "generated", _failing({7}))
    env = ToolsAttemptsEnv(template="Basic")
    with pytest.raises(EnvError, match=r"template 'Basic' has no instance for seed 7 \(reset\(seed=7\)\)"):
        env.reset(seed=7)
    with pytest.raises(EnvError, match=r"seed 7 \(options\['instance_seed'\]\)"):
        env.reset(options={"instance_seed": 7})
    with pytest.raises(EnvError, match="seed 7"):
        ToolsAttemptsEnv(template="Basic", num_levels=5, start_level=5).reset(seed=7)  # 5 + 7 % 5


def test_an_unseeded_reset_skips_seeds_that_do_not_generate(monkeypatch):
    monkeypatch.setattr(env_levels, "generated", _failing({0}))
    env = ToolsAttemptsEnv(template="Basic", num_levels=2)
    env.reset(seed=1)
    assert {env.reset()[1]["instance_seed"] for _ in range(6)} == {1}
    monkeypatch.setattr(env_levels, "generated", _failing({0, 1}))
    with pytest.raises(EnvError, match="in a row failed"):
        env.reset()


def test_a_seeded_reset_fixes_the_noisy_episode():
    import virtualtools as vt

    env = ToolsAttemptsEnv(template="Basic", noise=vt.NoiseModel.paper(), reward="distance")
    runs = []
    for _ in range(2):
        obs, _ = env.reset(seed=2)
        action = {"tool": 0, "position": np.array([90.0, 500.0], dtype=np.float32)}
        runs.append((obs["image"].tobytes(), env.step(action)[1]))
    assert runs[0] == runs[1]
