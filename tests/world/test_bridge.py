"""The bridge to the JS core: errors become EngineError, a dead worker is restarted."""

from __future__ import annotations

import os

import pytest

from handmade import make_level
from virtualtools import EngineError, simulate, simulate_many
from virtualtools.world.bridge import Engine, engine


@pytest.fixture(autouse=True, scope="module")
def node_engine():
    """These tests are about the node worker's bridge: they run on it (VT_ENGINE=node), also where the native
    core is built (tests/world/test_native_engine.py has the native core's own)."""
    old = os.environ.get("VT_ENGINE")
    os.environ["VT_ENGINE"] = "node"
    yield
    if old is None:
        os.environ.pop("VT_ENGINE", None)
    else:
        os.environ["VT_ENGINE"] = old


def test_a_core_error_is_an_engine_error_naming_the_problem():
    with pytest.raises(EngineError, match="unknown op"):
        engine().request("no-such-op")
    with pytest.raises(EngineError, match="not loaded"):
        engine().request("simulate", level_key="nope", level_dict=None)


def test_a_worker_that_dies_is_replaced_on_the_next_request():
    eng = Engine()
    level = make_level(
        {"Ball": {"type": "Ball", "color": "red", "density": 1, "position": [300, 300], "radius": 15}}, None
    )
    key, d = level.engine_payload()
    first = eng.request("simulate", level_key=key, level_dict=d, jobs=[{"tool": "obj1", "pos": [100, 100]}], options={})
    eng._proc.kill()
    eng._proc.wait()
    with pytest.raises(EngineError, match="stopped unexpectedly"):
        eng._call({"op": "hello"})
    again = eng.request("simulate", level_key=key, level_dict=d, jobs=[{"tool": "obj1", "pos": [100, 100]}], options={})
    assert again["results"] == first["results"]
    eng.close()
    assert simulate(level, "obj1", (100, 100)).legal


def test_a_request_larger_than_the_workers_read_buffer_arrives_whole():
    # 40,000 placements in one request: about 1.7 MB of JSON, read in several pieces.
    level = make_level(
        {"Ball": {"type": "Ball", "color": "red", "density": 1, "position": [300, 300], "radius": 15}}, None
    )
    actions = [("obj1", (100 + i % 400, 100)) for i in range(40_000)]
    outs = simulate_many(level, actions, max_time=0.1)
    assert len(outs) == 40_000 and all(o.legal for o in outs)
    assert outs[0] == simulate_many(level, actions[:1], max_time=0.1)[0]


def test_a_worker_keeps_a_bounded_number_of_levels(monkeypatch):
    import virtualtools.world.bridge as bridge

    monkeypatch.setattr(bridge, "MAX_LOADED", 3)
    eng = Engine()
    levels = [
        make_level(
            {"Ball": {"type": "Ball", "color": "red", "density": 1, "position": [300, 100 + i], "radius": 15}}, None
        )
        for i in range(6)
    ]
    try:
        for lv in levels + levels[::-1]:
            key, d = lv.engine_payload()
            r = eng.request("simulate", key, d, jobs=[{"tool": "obj1", "pos": [100, 100]}], options={})
            assert r["results"][0]["legal"]
        assert len(eng._loaded) == 3
        assert list(eng._loaded) == [lv.engine_payload()[0] for lv in levels[2::-1]]
    finally:
        eng.close()
