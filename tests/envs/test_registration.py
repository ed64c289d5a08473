"""Every registered id passes Gymnasium's env checker (bundled levels, user level files) or
constructs, resets and steps (generator templates, whose instances cost seconds to draw)."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import virtualtools.envs as vte

SUITE = Path(__file__).resolve().parents[2] / "src" / "virtualtools" / "levels" / "suite"


def checked(env: gym.Env) -> None:
    # The checker warns about the native action's Box(0, 600), which is in world pixels on
    # purpose (the wrappers give normalised spaces), and about checking a wrapped env.
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # (filters added later take precedence)
        warnings.filterwarnings("ignore", message=".*symmetric and normalized space.*")
        warnings.filterwarnings("ignore", message=".*different from the unwrapped version.*")
        check_env(env)


def test_every_bundled_level_and_template_is_registered():
    names = sorted(p.stem for p in SUITE.glob("*.json"))
    assert vte.suite_names() == names
    ids = set(gym.envs.registry)
    for n in names:
        assert f"VirtualTools/{n}-Place-v0" in ids and f"VirtualTools/{n}-Attempts-v0" in ids
    for t in vte.template_names():
        assert f"VirtualTools/Gen-{t}-Attempts-v0" in ids
    assert "VirtualTools/Level-v0" in ids
    assert set(vte.all_ids()) <= ids
    assert all(re.fullmatch(r"VirtualTools/[\w.-]+-v\d+", i) for i in vte.all_ids())


@pytest.mark.parametrize("env_id", vte.level_ids())
def test_check_env_passes_for_every_bundled_id(env_id):
    env = gym.make(env_id)
    checked(env)
    env.close()


@pytest.mark.parametrize("mode", ["place", "attempts"])
def test_check_env_passes_for_a_user_level_file(tmp_path, mode):
    path = tmp_path / "mine.json"
    path.write_text((SUITE / "Ledge.json").read_text())
    env = gym.make("VirtualTools/Level-v0", level_path=str(path), mode=mode)
    assert env.unwrapped.level.name == "mine"
    checked(env)


@pytest.mark.parametrize("env_id", vte.generator_ids())
def test_every_generator_id_resets_and_steps(env_id):
    env = gym.make(env_id)
    obs, info = env.reset(seed=0, options={"instance_seed": 0})
    assert info["instance_seed"] == 0 and env.observation_space.contains(obs)
    assert env.unwrapped.level.extra["meta"]["seed"] == 0
    obs, r, term, trunc, info = env.step(env.action_space.sample())
    assert env.observation_space.contains(obs) and isinstance(info["legal"], bool)


def test_check_env_passes_for_a_generator_id():
    checked(gym.make("VirtualTools/Gen-Delivery-Attempts-v0"))


@pytest.mark.parametrize("env_id", ["VirtualTools/Bridge_A-Place-v0", "VirtualTools/Bridge_A-Attempts-v0"])
def test_check_env_passes_with_noise_and_every_option(env_id):
    import virtualtools as vt

    options = {"reward": "distance", "trajectory_summary": True, "info_paths": True, "image_size": 64}
    env = gym.make(env_id, noise=vt.NoiseModel.paper(), max_objects=16, **options)
    checked(env)
    assert env.observation_space["image"].shape == (64, 64, 3)


def test_a_seeded_reset_draws_the_same_generated_instance():
    env = gym.make("VirtualTools/Gen-Delivery-Attempts-v0")
    o1, i1 = env.reset(seed=3)
    o2, i2 = env.reset(seed=3)
    assert i1["instance_seed"] == i2["instance_seed"]
    assert all(np.array_equal(o1[k], o2[k]) for k in o1)


def test_make_vec_of_a_place_id_defaults_to_the_batched_env():
    envs = gym.make_vec("VirtualTools/Ledge-Place-v0", num_envs=3)
    assert isinstance(envs, vte.ToolsPlacementVecEnv) and envs.num_envs == 3
    envs.close()


def test_unknown_names_raise_errors_that_name_them():
    from virtualtools.errors import VirtualToolsError

    with pytest.raises(VirtualToolsError, match="Bridge_A"):
        vte.ToolsAttemptsEnv("Bridge_AA")
    with pytest.raises(VirtualToolsError, match="Basik"):
        vte.ToolsAttemptsEnv(template="Basik")
    with pytest.raises(VirtualToolsError, match="reward"):
        vte.ToolsAttemptsEnv("Ledge", reward="dense")
    with pytest.raises(VirtualToolsError, match="mode"):
        vte.make_level_env(SUITE / "Ledge.json", mode="both")


def test_generated_instances_are_read_back_from_the_disk_cache(private_cache, monkeypatch):
    from virtualtools.envs import levels
    from virtualtools.levels.generators.base import Template

    first = levels.generated("Delivery", 1)
    files = list((private_cache / "generated").glob("Delivery-v*-s1-*.json"))
    assert len(files) == 1
    levels.generated.cache_clear()

    def no_generation(self, seed):
        raise AssertionError("a cached instance must not be generated again")

    monkeypatch.setattr(Template, "generate", no_generation)
    again = levels.generated("Delivery", 1)
    assert again.content_hash() == first.content_hash() and again.name == first.name == "Delivery_1"
    assert again.extra["meta"]["seed"] == 1
