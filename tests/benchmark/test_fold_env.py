"""VirtualTools/Fold-v0: one split of one fold of a setup, a level per episode, drawn from the
seeded np_random or named; its levels are the manifest's, built hash-checked; make_vec works;
and Gymnasium's checker passes."""

from __future__ import annotations

import json
import warnings
from collections import Counter

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import virtualtools.envs  # noqa: F401
from virtualtools.benchmark import SETUP_NAMES, load_setups
from virtualtools.benchmark.fold_env import FoldEnv
from virtualtools.benchmark.setups import Setups
from virtualtools.envs import EnvError
from virtualtools.envs.levels import SUITE_DIR
from virtualtools.world import Level

FOLD = "VirtualTools/Fold-v0"


def checked(env: gym.Env) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", message=".*symmetric and normalized space.*")
        warnings.filterwarnings("ignore", message=".*different from the unwrapped version.*")
        check_env(env)


@pytest.fixture
def cheap_levels(monkeypatch):
    """Setups.level replaced by a bundled level under the asked name: sampling tests over the
    generated splits without generating 80 instances. Returns the names asked for."""
    asked: list[str] = []
    data = json.loads((SUITE_DIR / "Ledge.json").read_text())

    def level(self, name, people_levels=None):
        asked.append(name)
        return Level.from_dict(data, name=name)

    monkeypatch.setattr(Setups, "level", level)
    return asked


def test_the_splits_are_the_manifests_and_train_and_test_are_disjoint():
    setups = load_setups()
    for setup in SETUP_NAMES:
        for f in setups.setup(setup):
            train = FoldEnv(setup=setup, fold=f.index, split="train")
            assert train.levels == f.train
            if setups.needs_people(setup):  # its test split is the paper's levels: no env without the folder
                assert set(f.test) == set(setups.people)
                continue
            test = FoldEnv(setup=setup, fold=f.index, split="test")
            assert test.levels == f.test and not set(train.levels) & set(test.levels)
    assert FoldEnv(setup="within_template", fold=0).split == "train"  # the default split


def test_the_test_split_with_the_papers_levels_is_disjoint_from_its_train_split(shared_levels):
    for f in load_setups().setup("generated_to_people"):
        test = FoldEnv(setup="generated_to_people", fold=f.index, split="test", levels_dir=shared_levels)
        assert test.levels == f.test and not set(test.levels) & set(f.train)


def test_each_reset_plays_a_level_of_the_split_and_covers_it(cheap_levels):
    env = gym.make(FOLD, setup="cross_template", fold=3, split="train")
    levels = env.unwrapped.levels
    assert len(levels) == 70
    env.reset(seed=0)
    seen = Counter(env.reset()[1]["level"] for _ in range(7000))
    assert set(seen) == set(levels)  # only the split's levels, and every one of them
    assert all(50 <= n <= 150 for n in seen.values())  # uniform: 100 each, sd 10
    assert set(cheap_levels) == set(levels)  # each built once, as Setups.level builds it
    assert len(cheap_levels) == len(levels)


def test_the_test_split_of_generated_to_people_plays_the_papers_levels(shared_levels):
    setups = load_setups()
    env = gym.make(FOLD, setup="generated_to_people", fold=0, split="test", levels_dir=str(shared_levels))
    env.reset(seed=1)
    seen = set()
    for _ in range(200):
        _, info = env.reset()
        seen.add(info["level"])
        level = env.unwrapped.level
        assert level.name == info["level"]
        assert level.content_hash() == setups.level(info["level"], shared_levels).content_hash()
    assert seen == set(setups.people)


def test_seeded_resets_reproduce_the_level_and_the_observation(cheap_levels):
    env = gym.make(FOLD, setup="within_template", fold=2, split="train")
    o1, i1 = env.reset(seed=7)
    o2, i2 = env.reset(seed=7)
    assert i1 == i2 and all(np.array_equal(o1[k], o2[k]) for k in o1)
    after = [env.reset()[1]["level"] for _ in range(5)]
    env.reset(seed=7)
    assert [env.reset()[1]["level"] for _ in range(5)] == after
    assert len({env.reset(seed=s)[1]["level"] for s in range(20)}) > 5


def test_a_level_named_in_the_options_is_played_and_one_outside_the_split_is_refused(cheap_levels):
    env = gym.make(FOLD, setup="within_template", fold=0, split="test")
    name = env.unwrapped.levels[3]
    assert env.reset(seed=0, options={"level": name})[1]["level"] == name
    train_only = load_setups().fold("within_template", 0).train[0]
    with pytest.raises(EnvError, match=rf"options\['level'\]='{train_only}' is not a level of the test split"):
        env.reset(options={"level": train_only})
    with pytest.raises(EnvError, match="is not a level"):
        env.reset(options={"level": 3})
    with pytest.raises(EnvError, match=r"unknown reset option\(s\) 'instance_seed' .*it takes 'level'"):
        env.reset(options={"instance_seed": 1})


def test_the_papers_levels_need_the_levels_folder():
    with pytest.raises(
        EnvError, match=r'holds 20 levels with people\'s data .*levels_dir="\.\./shared/tool-games/levels"'
    ):
        gym.make(FOLD, setup="generated_to_people", fold=0, split="test")
    gym.make(FOLD, setup="generated_to_people", fold=0, split="train")  # 80 generated levels: no folder needed
    with pytest.raises(EnvError, match="is not a folder"):
        gym.make(FOLD, setup="generated_to_people", fold=0, split="test", levels_dir="no/such/folder")


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({}, "setup must be one of within_template, cross_template, generated_to_people"),
        ({"setup": "within"}, "setup must be one of"),
        ({"setup": "within_template"}, r"fold must be an integer in 0\.\.9"),
        ({"setup": "within_template", "fold": 10}, r"fold must be an integer in 0\.\.9, got 10"),
        ({"setup": "within_template", "fold": "0"}, "fold must be an integer"),
        ({"setup": "within_template", "fold": True}, "fold must be an integer"),
        ({"setup": "within_template", "fold": 0, "split": "val"}, "split must be 'train' or 'test'"),
        ({"setup": "within_template", "fold": 0, "level": "Ledge"}, "takes no level="),
        ({"setup": "within_template", "fold": 0, "template": "Basic"}, "takes no template="),
        ({"setup": "within_template", "fold": 0, "max_attempt": 3}, r"unknown argument\(s\) max_attempt"),
    ],
)
def test_bad_arguments_raise_env_errors_that_name_them(kwargs, match):
    with pytest.raises(EnvError, match=match):
        gym.make(FOLD, **kwargs)


def test_the_attempts_env_arguments_pass_through(cheap_levels):
    env = gym.make(FOLD, setup="within_template", fold=0, split="test", max_attempts=3, reward="distance")
    assert env.observation_space["history"].shape == (3, 7)
    env.reset(seed=0)
    truncated = False
    for _ in range(3):
        _, _, terminated, truncated, info = env.step({"tool": 0, "position": np.array([310.0, 550.0], np.float32)})
        assert info["legal"] and not terminated
    assert truncated and env.unwrapped.max_attempts == 3


def test_a_closed_fold_env_refuses_step_and_reset(cheap_levels):
    env = gym.make(FOLD, setup="within_template", fold=0, split="test")
    env.reset(seed=0)
    env.close()
    with pytest.raises(EnvError, match="the environment is closed"):
        env.step(env.action_space.sample())
    with pytest.raises(EnvError, match="the environment is closed"):
        env.reset()


def test_make_vec_gives_copies_seeded_apart():
    kwargs = {"setup": "within_template", "fold": 0, "split": "test"}
    envs = gym.make_vec(FOLD, num_envs=3, vectorization_mode="sync", **kwargs)
    obs, infos = envs.reset(seed=10)
    assert obs["image"].shape == (3, 90, 90, 3)
    single = gym.make(FOLD, **kwargs)
    assert list(infos["level"]) == [single.reset(seed=10 + i)[1]["level"] for i in range(3)]  # copy i: seed + i
    assert set(infos["level"]) <= set(single.unwrapped.levels)
    envs.action_space.seed(0)
    obs, rewards, terms, truncs, infos = envs.step(envs.action_space.sample())
    assert rewards.shape == (3,) and infos["legal"].shape == (3,)
    envs.close()


def test_check_env_passes_for_the_fold_env():
    checked(gym.make(FOLD, setup="within_template", fold=0, split="test"))


def test_check_env_passes_for_the_fold_env_on_the_papers_levels(shared_levels):
    checked(gym.make(FOLD, setup="generated_to_people", fold=0, split="test", levels_dir=str(shared_levels)))
