"""Level templates: the registry, declared ranges, per-seed determinism and the S3.2 filter."""

from __future__ import annotations

import dataclasses
import inspect

import numpy as np
import pytest

from virtualtools.levels.batch import no_action_succeeds
from virtualtools.levels.build import DegenerateLevel
from virtualtools.levels.generators import UnknownTemplate, get, registry
from virtualtools.levels.generators.base import FILTER_RANGE
from virtualtools.levels.tools import BOX, POOL, draw_tools, transform

NAMES = list(registry())


def test_registry_has_the_papers_five_and_five_more():
    assert {"Basic", "Catapult", "Shafts", "Table", "Towers"} <= set(NAMES)
    assert len(NAMES) >= 10
    with pytest.raises(UnknownTemplate, match="did you mean 'Basic'"):
        get("Basik")


@pytest.mark.parametrize("name", NAMES)
def test_template_module_declares_ranges_and_version(name):
    t = get(name)
    module = inspect.getmodule(t.build)
    assert module.RANGES is t.ranges and module.VERSION == t.version
    assert all(lo < hi for lo, hi in t.ranges.values())
    assert len(inspect.getsource(module).splitlines()) < 150


def test_tools_fit_the_90px_box_and_rotate_by_quarter_turns():
    rng = np.random.default_rng(3)
    for _ in range(20):
        for polys in draw_tools(rng).values():
            pts = np.array([p for poly in polys for p in poly])
            assert np.ptp(pts[:, 0]) <= BOX + 1e-6 and np.ptp(pts[:, 1]) <= BOX + 1e-6
    bar = transform(POOL["long_bar"], quarter_turns=1)[0]
    xs, ys = zip(*bar, strict=True)
    assert max(ys) - min(ys) == pytest.approx(90) and max(xs) - min(xs) == pytest.approx(8)


def test_degenerate_draw_is_rejected_with_a_named_reason():
    t = get("Basic")
    params = {k: hi for k, (lo, hi) in t.ranges.items()}
    params["table_w"], params["gap"], params["cup_w"] = 320, 160, 110
    with pytest.raises(DegenerateLevel) as err:
        t.build(params, draw_tools(np.random.default_rng(0)))
    assert err.value.reason == "cup-outside-world"


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
def test_generate_is_deterministic_and_passes_the_filter(name):
    t = get(name)
    a, b = t.generate(11), t.generate(11)
    assert a.to_dict() == b.to_dict()
    meta = a.extra["meta"]
    assert (meta["generator"], meta["version"], meta["seed"]) == (name, t.version, 11)
    assert FILTER_RANGE[0] <= meta["filter_rate"] <= FILTER_RANGE[1]
    assert not no_action_succeeds(a)


def test_prescreen_rejects_a_hopeless_draw_after_k_placements():
    assert get("Catapult").prescreen == 25
    basic = get("Basic")
    params = dict(table_w=250, table_h=200, ball_r=14, ball_from_edge=60, gap=40, cup_w=80)
    level = basic.build(params, draw_tools(np.random.default_rng(0)))
    # Tools dropped right of the cup never touch the ball: no placement solves the level.
    hopeless = dataclasses.replace(basic, region=lambda p: (450, 300, 580, 580), prescreen=10)
    with pytest.raises(DegenerateLevel, match="first 10 placements") as err:
        hopeless.solve_rate(level, params, np.random.default_rng(0))
    assert err.value.reason == "too-hard"
