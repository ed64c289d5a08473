"""The rules of the environments against the real engine: illegal no-ops, truncation, success,
rewards, history, seeding, pickling, info and rendering."""

from __future__ import annotations

import pickle

import gymnasium as gym
import numpy as np
import pytest

import virtualtools as vt
import virtualtools.envs as vte
from virtualtools.envs import EnvError, ToolsAttemptsEnv, ToolsPlacementEnv


def act(tool: int, x: float, y: float) -> dict:
    return {"tool": tool, "position": np.array([x, y], dtype=np.float32)}


def same(a: dict, b: dict) -> bool:
    return a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)


def by_name(env: vte.ToolsEnv, sol: dict) -> dict:
    return act(env.view.tools.index(sol["tool"]), *sol["position"])


ILLEGAL = act(0, 10.0, 10.0)  # inside the left wall on every bundled level


def test_an_illegal_placement_is_a_no_op():
    env = ToolsAttemptsEnv("Bridge_A")
    obs, _ = env.reset(seed=0)
    obs2, r, term, trunc, info = env.step(ILLEGAL)
    assert (r, term, trunc) == (0.0, False, False)
    assert info["legal"] is False and info["reason"] == "overlap" and info["blocker"] == "_LeftWall"
    assert info["attempts"] == 0 and info["illegal_in_row"] == 1
    assert same(obs, obs2)


@pytest.mark.parametrize("cls", [ToolsAttemptsEnv, ToolsPlacementEnv])
def test_illegal_placements_in_a_row_truncate_and_a_legal_one_resets_the_count(cls, failures):
    env = cls("Bridge_A", max_illegal=3)
    env.reset(seed=0)
    for _ in range(2):
        assert env.step(ILLEGAL)[3] is False
    if cls is ToolsAttemptsEnv:
        fail = failures["Bridge_A"][0]
        *_, info = env.step(by_name(env, fail))
        assert info["legal"] and info["illegal_in_row"] == 0
        for _ in range(2):
            assert env.step(ILLEGAL)[3] is False
    _, r, term, trunc, info = env.step(ILLEGAL)
    assert (r, term, trunc) == (0.0, False, True) and info["illegal_in_row"] == 3
    with pytest.raises(EnvError, match="reset"):
        env.step(ILLEGAL)


def test_every_bundled_level_terminates_with_reward_1_on_its_certified_solution(solutions):
    for name, sols in solutions.items():
        env = ToolsAttemptsEnv(name)
        env.reset(seed=0)
        _, r, term, trunc, info = env.step(by_name(env, sols[0]))
        assert (r, term, trunc) == (1.0, True, False), name
        assert info["success"] and info["attempts"] == 1, name


def test_attempts_truncate_after_max_attempts_of_failures(failures):
    env = ToolsAttemptsEnv("Bridge_A", max_attempts=3)
    env.reset(seed=0)
    fails = failures["Bridge_A"]
    results = [env.step(by_name(env, fails[i % len(fails)]))[1:4] for i in range(3)]
    assert results == [(0.0, False, False), (0.0, False, False), (0.0, False, True)]


def test_a_placement_episode_ends_on_its_first_legal_placement(failures):
    env = ToolsPlacementEnv("Bridge_A")
    obs, _ = env.reset(seed=0)
    assert "history" not in obs
    env.step(ILLEGAL)
    _, r, term, trunc, info = env.step(by_name(env, failures["Bridge_A"][0]))
    assert (r, term, trunc) == (0.0, True, False) and info["legal"]


def test_the_distance_reward_is_the_papers_reward(failures):
    level = vt.load_level(vte.levels.SUITE_DIR / "Bridge_A.json")
    env = ToolsAttemptsEnv("Bridge_A", reward="distance")
    env.reset(seed=0)
    for fail in failures["Bridge_A"]:
        _, r, *_ = env.step(by_name(env, fail))
        outcome = vt.simulate(level, fail["tool"], fail["position"])
        assert r == pytest.approx(vt.reward(level, outcome))


def test_the_history_holds_the_last_attempts_latest_first(failures, solutions):
    env = ToolsAttemptsEnv("Bridge_A", history=2)
    env.reset(seed=0)
    fail, sol = failures["Bridge_A"][1], solutions["Bridge_A"][0]
    env.step(ILLEGAL)  # not an attempt: not in the history
    env.step(by_name(env, fail))
    obs, *_, info = env.step(by_name(env, sol))
    assert obs["history_mask"].tolist() == [1, 1]
    latest, first = obs["history"]
    t = env.view.tools.index(sol["tool"])
    assert latest[:3].tolist() == [float(i == t) for i in range(3)]
    assert latest[3:6].tolist() == pytest.approx([sol["position"][0] / 600, sol["position"][1] / 600, 1.0])
    assert latest[6] == 0.0
    assert first[5] == 0.0 and 0 < first[6] <= vte.features.MAX_DISTANCE


def test_seeded_noisy_episodes_repeat_and_different_seeds_differ():
    env = ToolsAttemptsEnv("Bridge_A", noise=vt.NoiseModel.paper(), reward="distance", info_paths=True)

    def run(seed: int) -> list:
        env.reset(seed=seed)
        return [env.step(act(1, 300.0, 500.0))[4]["min_distance"] for _ in range(3)]

    assert run(7) == run(7)
    assert run(7) != run(8)


PICKLED = {
    "attempts": lambda: gym.make("VirtualTools/Bridge_A-Attempts-v0"),
    "place": lambda: gym.make("VirtualTools/Bridge_A-Place-v0"),
    "box": lambda: vte.NormalizedBoxAction(gym.make("VirtualTools/Bridge_A-Attempts-v0")),
    "multidiscrete": lambda: vte.MultiDiscreteAction(gym.make("VirtualTools/Bridge_A-Place-v0")),
    "discrete": lambda: vte.DiscreteAction(gym.make("VirtualTools/Bridge_A-Attempts-v0")),
    "options": lambda: ToolsAttemptsEnv(
        "Bridge_A", trajectory_summary=True, render_mode="rgb_array", noise=vt.NoiseModel.paper()
    ),
    "template": lambda: gym.make("VirtualTools/Gen-Delivery-Attempts-v1"),
}


@pytest.mark.parametrize("kind", PICKLED)
def test_pickled_envs_give_the_same_observations_and_steps(kind):
    env = PICKLED[kind]()
    env.reset(seed=1)
    copy = pickle.loads(pickle.dumps(env))
    a, info_a = env.reset(seed=2)
    b, info_b = copy.reset(seed=2)
    assert same(a, b) and info_a == info_b
    env.action_space.seed(0)
    for _ in range(2):
        action = env.action_space.sample()
        sa, sb = env.step(action), copy.step(action)
        assert same(sa[0], sb[0]) and sa[1:4] == sb[1:4]
        if sa[2] or sa[3]:
            break


def test_info_carries_the_path_and_final_state_on_request(failures):
    env = ToolsAttemptsEnv("Bridge_A", info_paths=True)
    env.reset(seed=0)
    *_, info = env.step(by_name(env, failures["Bridge_A"][0]))
    assert set(info["path"]) == {"Ball", "PLACED"}
    assert info["path"]["Ball"].shape[1] == 3 and info["path"]["Ball"].shape[0] > 100
    assert set(info["final_state"]) == {"Ball", "PLACED"}
    plain = ToolsAttemptsEnv("Bridge_A")
    plain.reset(seed=0)
    assert "path" not in plain.step(by_name(plain, failures["Bridge_A"][0]))[4]


def test_the_trajectory_summary_shows_where_the_objects_ended(failures):
    env = ToolsAttemptsEnv("Bridge_A", trajectory_summary=True)
    obs, _ = env.reset(seed=0)
    ball = [n for n, _ in vte.features.rows(env.level)].index("Ball")
    assert obs["trajectory"][ball, 4] == 0  # nothing moved yet
    obs, *_, info = env.step(by_name(env, failures["Bridge_A"][0]))
    assert env.observation_space.contains(obs)
    assert obs["trajectory"][ball, 4] > 0 and obs["trajectory"][-1, 4] > 0  # ball and tool moved


def test_no_action_runs_the_level_with_nothing_placed():
    env = ToolsAttemptsEnv("Bridge_A")
    env.reset(seed=0)
    out = env.no_action()
    assert out.legal and not out.success
    assert out.min_distance == pytest.approx(vt.simulate_no_action(env.level).min_distance)


def test_the_observation_describes_the_scene():
    env = ToolsAttemptsEnv("Bridge_A")
    obs, _ = env.reset(seed=0)
    names = [n for n, _ in vte.features.rows(env.level)]
    assert obs["object_mask"].sum() == len(names)
    f = dict(zip(vte.FEATURES, obs["objects"][names.index("Ball")]))
    assert f["type_Ball"] == f["dynamic"] == f["target"] == f["color_red"] == 1
    g = dict(zip(vte.FEATURES, obs["objects"][names.index("Goal")]))
    assert g["type_Goal"] == g["goal"] == g["color_green"] == 1 and g["dynamic"] == 0
    img = obs["image"]
    assert img.shape == (90, 90, 3) and img.dtype == np.uint8
    assert (img[5, 45] == 255).all() and (img[-5, 10] < 60).all()  # sky on top, ground below
    assert obs["tools"].shape == (3, 30, 30, 3) and (obs["tools"][:, :, :, 2] > 200).any()


def test_rgb_array_frames_show_the_last_placement(failures):
    env = ToolsAttemptsEnv("Bridge_A", render_mode="rgb_array", render_size=120)
    env.reset(seed=0)
    before = env.render()
    env.step(by_name(env, failures["Bridge_A"][0]))
    after = env.render()
    assert before.shape == after.shape == (120, 120, 3) and before.dtype == np.uint8
    assert not np.array_equal(before, after)


def test_human_rendering_does_not_fail_headless(monkeypatch, failures):
    monkeypatch.setenv("MPLBACKEND", "Agg")
    env = ToolsAttemptsEnv("Bridge_A", render_mode="human")
    env.reset(seed=0)
    env.step(by_name(env, failures["Bridge_A"][0]))
    assert env.render() is None
    env.close()
    env.close()


def test_steps_out_of_order_and_bad_actions_raise():
    from virtualtools.errors import PlacementError

    env = ToolsAttemptsEnv("Bridge_A")
    with pytest.raises(EnvError, match="reset"):
        env.step(ILLEGAL)
    env.reset(seed=0)
    with pytest.raises(PlacementError, match="tool"):
        env.step(act(3, 100.0, 100.0))
    with pytest.raises(PlacementError, match="position"):
        env.step({"tool": 0, "position": [np.nan, 1.0]})


@pytest.mark.parametrize(
    "position",
    ["100,200", "ab", ["100", "200"], [100, "200"], [[1.0], [2.0, 3.0]], {"x": 1, "y": 2}, None, [True, False]],
    ids=["string", "letters", "strings", "mixed", "ragged", "dict", "none", "bools"],
)
def test_a_position_that_is_not_two_numbers_is_a_placement_error(position):
    from virtualtools.errors import PlacementError

    env = ToolsAttemptsEnv("Bridge_A")
    env.reset(seed=0)
    with pytest.raises(PlacementError, match="position is two finite numbers"):
        env.step({"tool": 0, "position": position})
    with pytest.raises(PlacementError, match="position"):
        env.step((0, position))
    assert env.attempts == 0 and env.illegal_in_row == 0  # a refused action is not a step


def test_a_closed_env_refuses_step_and_reset():
    env = ToolsAttemptsEnv("Bridge_A")
    env.reset(seed=0)
    env.close()
    with pytest.raises(EnvError, match="the environment is closed"):
        env.step(ILLEGAL)
    with pytest.raises(EnvError, match="the environment is closed"):
        env.reset(seed=0)
    env.close()  # again: harmless
    made = gym.make("VirtualTools/Bridge_A-Place-v0")
    made.reset(seed=0)
    made.close()
    with pytest.raises(EnvError, match="closed"):
        made.step(made.action_space.sample())


def test_unknown_reset_options_are_refused_with_the_known_ones():
    level_env = ToolsAttemptsEnv("Bridge_A")
    with pytest.raises(EnvError, match=r"unknown reset option\(s\) 'instance_seed' .*it takes none"):
        level_env.reset(options={"instance_seed": 1})
    with pytest.raises(EnvError, match="options are a dict"):
        level_env.reset(options="instance_seed")
    with pytest.raises(EnvError, match="options are a dict"):
        level_env.reset(options=[("level", "x")])
    level_env.reset(options={})
    level_env.reset(options=None)
    template_env = ToolsAttemptsEnv(template="Basic")
    with pytest.raises(EnvError, match=r"'level', 'seed' for this env: it takes 'instance_seed'"):
        template_env.reset(options={"seed": 1, "level": "Basic_1"})
    with pytest.raises(EnvError, match="instance_seed"):
        template_env.reset(options={"instance_seed": -1})


def test_an_argument_the_env_does_not_take_is_an_env_error():
    with pytest.raises(EnvError, match=r"unknown argument\(s\) max_attempt: .*max_attempts"):
        ToolsAttemptsEnv("Bridge_A", max_attempt=3)
    with pytest.raises(EnvError, match="rewards"):
        gym.make("VirtualTools/Bridge_A-Place-v0", rewards="distance")


def test_a_placement_env_takes_no_attempt_limit():
    with pytest.raises(EnvError, match="one placement: it takes no max_attempts"):
        gym.make("VirtualTools/Bridge_A-Place-v0", max_attempts=3)
