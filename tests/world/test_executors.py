"""Every executor gives the same outcomes as the serial one (emcee's backend test)."""

from __future__ import annotations

import pytest

from handmade import cup, make_level
from virtualtools import NoiseModel
from virtualtools import simulate_many as simulate_many_
from virtualtools.world.executors import ProcessPool, resolve_executor


def simulate_many(*args, **kw):
    """The batch API with every body's final pose returned (these tests compare them)."""
    return simulate_many_(*args, final_state=True, **kw)


def level():
    return make_level(
        {
            "Cup": cup(400, 500, 100),
            "Ball": {"type": "Ball", "color": "red", "density": 1, "position": [300, 300], "radius": 15},
            "Plank": {
                "type": "Poly",
                "color": "blue",
                "density": 1,
                "vertices": [[250, 250], [250, 260], [380, 260], [380, 250]],
            },
            "Post": {
                "type": "Poly",
                "color": "black",
                "density": 0,
                "vertices": [[300, 0], [300, 250], [310, 250], [310, 0]],
            },
        },
        {"type": "SpecificInGoal", "goal": "Cup", "obj": "Ball", "duration": 1},
    )


ACTIONS = [(t, (x, y)) for t in ("obj1", "obj2") for x in (260, 290, 330, 360) for y in (320, 400, 480)]


def signature(outs):
    return [(o.legal, o.success, o.time, o.min_distance, o.final_state) for o in outs]


@pytest.fixture(scope="module")
def serial():
    return signature(simulate_many(level(), ACTIONS * 3, NoiseModel.paper(), seeds=42))


def test_noisy_runs_differ_from_each_other(serial):
    assert len({s[4]["Ball"] for s in serial if s[0]}) > len(ACTIONS)


def test_process_pool_matches_serial(serial):
    pool = ProcessPool(2)
    try:
        assert (
            signature(simulate_many(level(), ACTIONS * 3, NoiseModel.paper(), seeds=42, executor=pool, chunk_size=7))
            == serial
        )
    finally:
        pool.close()


def test_ray_matches_serial(serial):
    pytest.importorskip("ray", reason="the Ray executor needs the [ray] extra")
    ray_ex = resolve_executor("ray")
    assert signature(simulate_many(level(), ACTIONS * 3, NoiseModel.paper(), seeds=42, executor=ray_ex)) == serial


def test_deterministic_batches_match_single_simulations():
    from virtualtools import simulate

    lv = level()
    batch = simulate_many(lv, ACTIONS, executor=2)
    single = [simulate(lv, t, p, path=False) for t, p in ACTIONS]
    assert signature(batch) == signature(single)


def test_unknown_executor_is_refused():
    from virtualtools import VirtualToolsError

    with pytest.raises(VirtualToolsError, match="unknown executor"):
        resolve_executor("cluster-of-dreams")
