"""The action wrappers: their mappings, round trips, and Gymnasium's checker on each."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import virtualtools.envs as vte
from virtualtools.errors import PlacementError

WRAPPERS = [vte.NormalizedBoxAction, vte.MultiDiscreteAction, vte.DiscreteAction]


@pytest.mark.parametrize("wrapper", WRAPPERS)
@pytest.mark.parametrize("env_id", ["VirtualTools/Bridge_A-Place-v0", "VirtualTools/Bridge_A-Attempts-v0"])
def test_check_env_passes_for_every_wrapper(wrapper, env_id):
    env = wrapper(gym.make(env_id))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", message=".*different from the unwrapped version.*")
        check_env(env)


def test_discrete_and_multidiscrete_round_trip_over_every_action():
    base = vte.ToolsPlacementEnv("Bridge_A")
    d, md = vte.DiscreteAction(base, grid=20), vte.MultiDiscreteAction(base, grid=20)
    assert d.action_space.n == 3 * 20 * 20 and md.action_space.nvec.tolist() == [3, 20, 20]
    seen = set()
    for a in range(d.action_space.n):
        tool, pos = d.placement(a)
        assert d.to_action(tool, pos) == a
        m = md.to_action(tool, pos)
        assert md.placement(m) == (tool, pos)
        assert a == m[0] * 400 + m[1] * 20 + m[2]
        seen.add((tool, pos))
    assert len(seen) == 1200
    assert d.placement(0) == (0, (15.0, 15.0)) and d.placement(1199) == (2, (585.0, 585.0))
    assert d.placement(1) == (0, (15.0, 45.0))  # j (rows, from the bottom) varies fastest


def test_the_box_wrapper_picks_tools_by_thirds_and_scales_positions():
    w = vte.NormalizedBoxAction(vte.ToolsPlacementEnv("Bridge_A"))
    assert [w.placement([t, 0, 0])[0] for t in (-1, -0.34, -0.33, 0.33, 0.34, 1)] == [0, 0, 1, 1, 2, 2]
    assert w.placement([0, -1, 1])[1] == (0.0, 600.0)
    for tool in range(3):
        for pos in [(150.0, 230.0), (0.0, 599.0), (300.0, 300.0)]:
            t, p = w.placement(w.to_action(tool, pos))
            assert t == tool and p == pytest.approx(pos, abs=1e-3)


def test_wrapped_steps_are_the_native_steps():
    w = vte.DiscreteAction(vte.ToolsAttemptsEnv("Bridge_A"))
    native = vte.ToolsAttemptsEnv("Bridge_A")
    w.reset(seed=0)
    native.reset(seed=0)
    for a in [0, 57, 431, 1100]:
        tool, pos = w.placement(a)
        ow, rw, tw, uw, iw = w.step(a)
        on, rn, tn, un, i_n = native.step({"tool": tool, "position": np.array(pos, dtype=np.float32)})
        assert (rw, tw, uw) == (rn, tn, un) and iw == i_n
        if tw or uw:
            break


def test_actions_outside_the_spaces_raise():
    base = vte.ToolsPlacementEnv("Bridge_A")
    with pytest.raises(PlacementError, match="Discrete"):
        vte.DiscreteAction(base).placement(1200)
    with pytest.raises(PlacementError, match="MultiDiscrete"):
        vte.MultiDiscreteAction(base).placement([0, 20, 0])
    with pytest.raises(PlacementError, match="grid"):
        vte.DiscreteAction(base, grid=0)


BAD_BOX = {
    "nan": [0.0, np.nan, 0.0],
    "inf": [0.0, 0.0, np.inf],
    "above": [1.0001, 0.0, 0.0],
    "below": [0.0, -1.5, 0.0],
    "float32 above": np.array([0.0, 0.0, np.nextafter(np.float32(1), np.float32(2))], dtype=np.float32),
}
BAD_BOX_SHAPE = {
    "two": [0.0, 0.0],
    "four": [0.0, 0.0, 0.0, 0.0],
    "batched": [[0.0, 0.0, 0.0]],
    "string": "0 0 0",
    "strings": ["0", "0", "0"],
    "ragged": [[0.0], [0.0, 0.0]],
    "none": None,
}


@pytest.mark.parametrize("action", BAD_BOX.values(), ids=BAD_BOX.keys())
def test_the_box_wrapper_refuses_out_of_range_or_nan_components_instead_of_clipping(action):
    w = vte.NormalizedBoxAction(vte.ToolsAttemptsEnv("Bridge_A"))
    with pytest.raises(PlacementError, match=r"outside Box\(-1, 1, \(3,\)\)"):
        w.placement(action)
    w.reset(seed=0)
    with pytest.raises(PlacementError, match="Box"):
        w.step(action)
    assert w.unwrapped.attempts == 0 and w.unwrapped.illegal_in_row == 0


@pytest.mark.parametrize("action", BAD_BOX_SHAPE.values(), ids=BAD_BOX_SHAPE.keys())
def test_the_box_wrapper_refuses_a_wrong_shape_or_a_non_number(action):
    w = vte.NormalizedBoxAction(vte.ToolsAttemptsEnv("Bridge_A"))
    with pytest.raises(PlacementError, match=r"not in Box\(-1, 1, \(3,\)\)"):
        w.placement(action)


def test_the_box_wrapper_takes_its_bounds_exactly():
    w = vte.NormalizedBoxAction(vte.ToolsAttemptsEnv("Bridge_A"))
    assert w.placement(np.array([1, 1, 1], dtype=np.float32)) == (2, (600.0, 600.0))
    assert w.placement([-1, -1, -1]) == (0, (0.0, 0.0))  # integers are numbers too


BAD_MULTI = {
    "short": [0, 1],
    "long": [0, 1, 2, 3],
    "batched": [[0, 1, 2]],
    "floats": [0.0, 1.0, 2.0],
    "fraction": [0.5, 1, 2],
    "nan": [0, np.nan, 2],
    "string": "012",
    "bools": [True, False, True],
    "none": None,
}


@pytest.mark.parametrize("action", BAD_MULTI.values(), ids=BAD_MULTI.keys())
def test_the_multidiscrete_wrapper_refuses_a_wrong_length_or_non_integers(action):
    w = vte.MultiDiscreteAction(vte.ToolsAttemptsEnv("Bridge_A"))
    with pytest.raises(PlacementError, match=r"not in MultiDiscrete\(\[3, 20, 20\]\)"):
        w.placement(action)
    w.reset(seed=0)
    with pytest.raises(PlacementError, match="MultiDiscrete"):
        w.step(action)


@pytest.mark.parametrize("action", [3.0, "5", -1, [5], np.nan, None, True], ids=str)
def test_the_discrete_wrapper_refuses_non_integers_and_out_of_range(action):
    w = vte.DiscreteAction(vte.ToolsAttemptsEnv("Bridge_A"))
    with pytest.raises(PlacementError, match=r"outside Discrete\(1200\)"):
        w.placement(action)


def test_the_wrappers_take_numpy_integers_and_unsigned_ones():
    base = vte.ToolsAttemptsEnv("Bridge_A")
    assert vte.MultiDiscreteAction(base).placement(np.array([1, 2, 3], dtype=np.uint8)) == (1, (75.0, 105.0))
    assert vte.DiscreteAction(base).placement(np.int32(1)) == (0, (15.0, 45.0))
