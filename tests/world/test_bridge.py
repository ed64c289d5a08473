"""The bridge to the JS core: errors become EngineError, a dead worker is restarted."""

from __future__ import annotations

import pytest

from handmade import make_level
from virtualtools import EngineError, simulate
from virtualtools.world.bridge import Engine, engine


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
