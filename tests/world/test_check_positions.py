"""``check_positions``: one tool at many positions in one call, the same verdicts as ``check_many``
(the legality requests of the node worker) on every shared level, both rules, both cores."""

from __future__ import annotations

import numpy as np
import pytest

from virtualtools import PlacementError, load_level
from virtualtools.world import check_many, check_positions, native


def positions(rng: np.random.Generator, n: int) -> np.ndarray:
    """Uniform over a margin around the world (so some are outside), and whole-pixel ones on
    the world's edge (where the rule's strict inequalities decide)."""
    xy = rng.uniform(-20.0, 620.0, size=(n, 2))
    xy[: n // 10] = rng.integers(0, 601, size=(n // 10, 2)).astype(float)
    return xy


@pytest.fixture(scope="module")
def levels(shared_levels):
    return [load_level(p) for p in shared_levels]


@pytest.mark.slow
@pytest.mark.parametrize("rule", ["chipmunk7", "exact"])
def test_the_same_verdicts_as_check_many_on_every_level(levels, rule, monkeypatch):
    rng = np.random.default_rng(7)
    cores = ["node"] + (["native"] if native.available() else [])
    compared = 0
    for level in levels:
        for tool in level.tool_order:
            xy = positions(rng, 400)
            monkeypatch.setenv("VT_ENGINE", "node")
            want = check_many(level, [(tool, (x, y)) for x, y in xy.tolist()], rule=rule)
            for core in cores:
                monkeypatch.setenv("VT_ENGINE", core)
                legal, why, blocker = check_positions(level, tool, xy, rule=rule, reasons=True)
                assert legal.dtype == bool and legal.shape == (len(xy),)
                assert legal.tolist() == [c.legal for c in want], (level.name, tool, core)
                assert why == [c.reason for c in want], (level.name, tool, core)
                assert blocker == [c.blocker for c in want], (level.name, tool, core)
                mask, none1, none2 = check_positions(level, tool, xy, rule=rule)
                assert mask.tolist() == legal.tolist() and none1 is None and none2 is None
            compared += len(xy)
    assert compared >= 20_000
    assert any(c for c in want) and not all(c for c in want)  # both verdicts occur


def test_an_empty_batch_and_a_writable_answer(levels):
    level = levels[0]
    tool = level.tool_order[0]
    legal, _, _ = check_positions(level, tool, np.empty((0, 2)))
    assert legal.shape == (0,)
    legal, _, _ = check_positions(level, tool, [[300.0, 300.0], [-5.0, 300.0]])
    legal[0] = True  # the prior marks moved draws legal in place
    assert legal.tolist()[1] is False


@pytest.mark.parametrize(
    ("tool", "xy", "match"),
    [
        ("obj1", [[1.0, float("nan")]], "finite"),
        ("obj1", [[1.0, float("inf")]], "finite"),
        ("obj1", [1.0, 2.0], r"\(n, 2\)"),
        ("obj1", [[1.0, 2.0, 3.0]], r"\(n, 2\)"),
        ("obj1", [["a", "b"]], "numbers"),
        ("obj9", [[1.0, 2.0]], "no tool 'obj9'"),
    ],
)
def test_bad_input_is_a_placement_error_naming_it(levels, tool, xy, match):
    with pytest.raises(PlacementError, match=match):
        check_positions(levels[0], tool, xy)


def test_an_unknown_rule_is_refused(levels):
    with pytest.raises(PlacementError, match="rule must be one of"):
        check_positions(levels[0], "obj1", [[1.0, 2.0]], rule="pymunk")
