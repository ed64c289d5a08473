"""The paper's normalised min-distance reward (S2.3.2)."""

from __future__ import annotations

import pytest

from handmade import cup, make_level
from virtualtools import NoiseModel, simulate, simulate_many
from virtualtools.world import baseline_distance, reward, simulate_no_action


def level():
    ball = {"type": "Ball", "color": "red", "density": 1, "position": [100, 216], "radius": 15}
    table = {"type": "Poly", "color": "black", "density": 0, "vertices": [[0, 0], [0, 200], [300, 200], [300, 0]]}
    return make_level(
        {"Table": table, "Goal": cup(430, 520, 100), "Ball": ball},
        {"type": "SpecificInGoal", "goal": "Goal", "obj": "Ball", "duration": 1},
    )


def test_reward_is_one_minus_the_normalised_min_distance():
    lv = level()
    base = simulate_no_action(lv, stop_early=False)
    assert not base.success and base.min_distance > 0
    assert baseline_distance(lv) == base.min_distance
    push = simulate(lv, "obj1", (50, 230), path=False)  # knocks the ball towards the goal
    r = reward(lv, push)
    assert r == pytest.approx(1 - push.min_distance / base.min_distance)
    assert reward(lv, push, baseline=2 * base.min_distance) == pytest.approx(
        1 - push.min_distance / (2 * base.min_distance)
    )


def test_success_scores_one_and_illegal_zero():
    lv = level()
    out = simulate(lv, "obj1", (100, 210), path=False)  # overlaps the table
    assert not out.legal and reward(lv, out) == 0.0
    cupped = make_level(
        {
            "Goal": cup(430, 520, 100),
            "Ball": {"type": "Ball", "color": "red", "density": 1, "position": [475, 200], "radius": 15},
        },
        {"type": "SpecificInGoal", "goal": "Goal", "obj": "Ball", "duration": 1},
    )
    solved = simulate(cupped, "obj1", (100, 100), path=False)
    assert solved.success and reward(cupped, solved) == 1.0


def test_noisy_baseline_is_the_mean_of_seeded_noisy_runs_and_is_cached():
    lv = level()
    noise = NoiseModel.paper()
    b = baseline_distance(lv, noise, runs=4, seed=3)
    outs = simulate_many(lv, [(None, (0, 0))] * 4, noise, seeds=3)
    assert b == pytest.approx(sum(o.min_distance for o in outs) / 4)
    assert baseline_distance(lv, noise, runs=4, seed=3) == b


def test_a_level_whose_target_is_the_tool_has_no_no_action_target():
    # Nothing placed: the goal about the PLACED tool cannot be met, and there is no target to
    # measure, so the baseline is infinite and a failing placement scores 0.
    lv = make_level(
        {"Goal": cup(430, 520, 100)},
        {"type": "SpecificInGoal", "goal": "Goal", "obj": "PLACED", "duration": 1},
    )
    base = simulate_no_action(lv)
    assert base.legal and not base.success and base.min_distance == float("inf")
    miss = simulate(lv, "obj1", (100, 100), path=False)
    assert not miss.success and 0 < miss.min_distance < float("inf")
    assert reward(lv, miss) == 0.0
    assert simulate(lv, "obj1", (475, 200), path=False).success
