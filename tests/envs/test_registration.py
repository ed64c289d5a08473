"""Every registered id passes Gymnasium's env checker: bundled levels, user level files, the
paper's levels (given the published levels folder), generator templates (restricted to two
instances each, which cost seconds to draw; one with no restriction) and the Fold env (in
tests/benchmark/test_fold_env.py)."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import virtualtools.envs as vte
from virtualtools.envs import EnvError
from virtualtools.envs.registration import PAPER_LEVELS

SUITE = Path(__file__).resolve().parents[2] / "src" / "virtualtools" / "levels" / "suite"


def checked(env: gym.Env) -> None:
    # The checker warns about the native action's Box(0, 600), which is in world pixels on
    # purpose (the wrappers give normalised spaces), and about checking a wrapped env.
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # (filters added later take precedence)
        warnings.filterwarnings("ignore", message=".*symmetric and normalized space.*")
        warnings.filterwarnings("ignore", message=".*different from the unwrapped version.*")
        check_env(env)


def test_every_bundled_level_template_and_paper_level_is_registered():
    names = sorted(p.stem for p in SUITE.glob("*.json"))
    assert vte.suite_names() == names
    ids = set(gym.envs.registry)
    for n in names:
        assert f"VirtualTools/{n}-Place-v0" in ids and f"VirtualTools/{n}-Attempts-v0" in ids
    for t in vte.template_names():
        assert f"VirtualTools/Gen-{t}-Attempts-v1" in ids  # v1: reset(seed=k) plays instance k
        assert f"VirtualTools/Gen-{t}-Attempts-v0" not in ids
    for n in PAPER_LEVELS:
        assert f"VirtualTools/Paper-{n}-Place-v0" in ids and f"VirtualTools/Paper-{n}-Attempts-v0" in ids
    assert "VirtualTools/Level-v0" in ids and "VirtualTools/Fold-v0" in ids
    assert set(vte.all_ids()) <= ids
    assert len(vte.all_ids()) == 2 * len(names) + len(vte.template_names()) + 2 * 20 + 2
    assert all(re.fullmatch(r"VirtualTools/[\w.-]+-v\d+", i) for i in vte.all_ids())


def test_the_paper_level_names_are_the_setups_manifests_and_no_bundled_level_takes_one():
    from virtualtools.benchmark import load_setups

    people = list(load_setups().people)
    assert list(PAPER_LEVELS) == people and len(people) == 20
    assert not set(vte.suite_names()) & set(people)
    ids = set(gym.envs.registry)
    for old in ("Shafts_A", "Shafts_B", "Unsupport"):  # the renamed bundled levels' old ids are gone
        assert f"VirtualTools/{old}-Place-v0" not in ids and f"VirtualTools/{old}-Attempts-v0" not in ids
    for new in ("TwinShafts_A", "TwinShafts_B", "SlidingPost"):
        assert f"VirtualTools/{new}-Attempts-v0" in ids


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
def test_check_env_passes_for_every_generator_id(env_id):
    # num_levels=2: the checker's resets (seeds 123, 456 and unseeded ones) play instances 0 and 1.
    env = gym.make(env_id, num_levels=2)
    checked(env)
    obs, info = env.reset(seed=0, options={"instance_seed": 1})
    assert info["instance_seed"] == 1 and env.observation_space.contains(obs)
    assert env.unwrapped.level.extra["meta"]["seed"] == 1
    obs, r, term, trunc, info = env.step(env.action_space.sample())
    assert env.observation_space.contains(obs) and isinstance(info["legal"], bool)


def test_check_env_passes_for_a_generator_id_over_all_its_instances():
    checked(gym.make("VirtualTools/Gen-Delivery-Attempts-v1"))


@pytest.mark.parametrize("env_id", vte.paper_ids())
def test_check_env_passes_for_every_paper_id(env_id, shared_levels):
    env = gym.make(env_id, levels_dir=str(shared_levels))
    checked(env)
    assert env.unwrapped.level.name == env_id.split("/")[1].split("-")[1]
    env.close()


def test_a_paper_id_plays_the_manifests_level(shared_levels):
    from virtualtools.benchmark import load_setups
    from virtualtools.world import load_level

    setups = load_setups()
    for name in ("Gap", "Shafts_A", "Launch_A", "Launch_B", "Towers_A"):
        for mode in ("Attempts", "Place"):
            env = gym.make(f"VirtualTools/Paper-{name}-{mode}-v0", levels_dir=shared_levels)
            level = env.unwrapped.level
            assert level.name == name and level.content_hash() == setups.level(name, shared_levels).content_hash()
            _, info = env.reset(seed=0)
            assert info["level"] == name
    assert isinstance(
        gym.make("VirtualTools/Paper-Gap-Place-v0", levels_dir=shared_levels).unwrapped, vte.ToolsPlacementEnv
    )
    # Launch_A is played on the release's Launch_B.json (the swap the manifest records), and is
    # not the bundled level of any name.
    launch_a = gym.make("VirtualTools/Paper-Launch_A-Attempts-v0", levels_dir=shared_levels).unwrapped.level
    assert launch_a.content_hash() == load_level(shared_levels / "Original" / "Launch_B.json").content_hash()
    shafts = gym.make("VirtualTools/Paper-Shafts_A-Attempts-v0", levels_dir=shared_levels).unwrapped.level
    assert shafts.content_hash() != vte.ToolsAttemptsEnv("TwinShafts_A").level.content_hash()


def test_a_paper_id_without_the_levels_folder_says_what_to_pass(tmp_path):
    with pytest.raises(EnvError, match=r'Paper-Gap-Attempts-v0 .*levels_dir="\.\./shared/tool-games/levels"'):
        gym.make("VirtualTools/Paper-Gap-Attempts-v0")
    with pytest.raises(EnvError, match="is not a folder"):
        gym.make("VirtualTools/Paper-Gap-Place-v0", levels_dir=str(tmp_path / "absent"))
    from virtualtools.benchmark.setups import SetupError

    (tmp_path / "Original").mkdir()
    with pytest.raises(SetupError, match="Gap"):  # a folder without the level file
        gym.make("VirtualTools/Paper-Gap-Attempts-v0", levels_dir=str(tmp_path))
    (tmp_path / "Original" / "Gap.json").write_text((SUITE / "Ledge.json").read_text())
    with pytest.raises(SetupError, match="SHA-256"):  # another level under the paper's name
        gym.make("VirtualTools/Paper-Gap-Attempts-v0", levels_dir=str(tmp_path))


@pytest.mark.parametrize("env_id", ["VirtualTools/Bridge_A-Place-v0", "VirtualTools/Bridge_A-Attempts-v0"])
def test_check_env_passes_with_noise_and_every_option(env_id):
    import virtualtools as vt

    options = {"reward": "distance", "trajectory_summary": True, "info_paths": True, "image_size": 64}
    env = gym.make(env_id, noise=vt.NoiseModel.paper(), max_objects=16, **options)
    checked(env)
    assert env.observation_space["image"].shape == (64, 64, 3)


def test_a_seeded_reset_draws_the_same_generated_instance():
    env = gym.make("VirtualTools/Gen-Delivery-Attempts-v1")
    o1, i1 = env.reset(seed=3)
    o2, i2 = env.reset(seed=3)
    assert i1["instance_seed"] == i2["instance_seed"] == 3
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
