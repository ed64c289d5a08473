"""The action cache: seeded, simulated with the real engine, stored and read back, keyed by
the engine version."""

from __future__ import annotations

import numpy as np
import pytest

import virtualtools as vt
import virtualtools.envs as vte
import virtualtools.envs.cache as cache_mod
from virtualtools.world import versions


def test_the_cache_is_computed_once_then_read_back(tmp_path, monkeypatch):
    c = vte.action_cache("Bridge_A", per_tool=12, seed=3, cache_dir=tmp_path)
    assert len(c) == 36 and c.path.exists() and c.path.parent == tmp_path / "actions"
    assert c.engine == vt.engine_version() and c.tools == ("obj1", "obj2", "obj3")
    assert np.bincount(c.tool).tolist() == [12, 12, 12]
    level = vt.load_level(vte.levels.SUITE_DIR / "Bridge_A.json")
    assert all(x.legal for x in vt.check_many(level, c.actions()))
    for k in (0, 13, 35):
        out = vt.simulate(level, *c.actions(k)[0])
        assert out.success == c.success[k] and out.min_distance == c.min_distance[k]
        assert c.reward[k] == pytest.approx(vt.reward(level, out))

    def no_simulation(*a, **k):
        raise AssertionError("a cached level must not be simulated again")

    monkeypatch.setattr(cache_mod, "simulate_many", no_simulation)
    again = vte.action_cache("Bridge_A", per_tool=12, seed=3, cache_dir=tmp_path)
    for name in ("tool", "position", "success", "min_distance", "reward"):
        assert np.array_equal(getattr(again, name), getattr(c, name))


def test_the_cache_is_seeded_and_keyed_by_the_engine(tmp_path, monkeypatch):
    a = vte.action_cache("Ledge", per_tool=5, seed=0, cache_dir=tmp_path)
    b = vte.action_cache("Ledge", per_tool=5, seed=1, cache_dir=tmp_path)
    assert a.path != b.path and not np.array_equal(a.position, b.position)
    monkeypatch.setattr(versions, "engine_version", lambda: "another engine")
    c = vte.action_cache("Ledge", per_tool=5, seed=0, cache_dir=tmp_path)
    assert c.path != a.path and c.engine == "another engine"
    assert np.array_equal(c.position, a.position)  # the same seeded placements, simulated anew


def test_ranking_puts_successes_first(tmp_path):
    c = vte.action_cache("Bridge_A", per_tool=30, seed=0, cache_dir=tmp_path)
    order = c.ranked()
    assert c.success.any()
    assert c.success[order[: c.success.sum()]].all()
    assert np.all(np.diff(c.reward[order]) <= 0)
    assert c.success_rate() == pytest.approx(c.success.mean())


def test_bad_arguments_and_files_raise(tmp_path):
    with pytest.raises(cache_mod.CacheError, match="per_tool"):
        vte.action_cache("Ledge", per_tool=0, cache_dir=tmp_path)
    c = vte.action_cache("Ledge", per_tool=2, cache_dir=tmp_path)
    c.path.write_bytes(b"not a zip")
    with pytest.raises(cache_mod.CacheError, match="not a readable action cache"):
        vte.action_cache("Ledge", per_tool=2, cache_dir=tmp_path)
    assert vte.action_cache("Ledge", per_tool=2, cache_dir=tmp_path, refresh=True).success.shape == (6,)


def test_the_cache_dir_follows_the_environment_variable(tmp_path, monkeypatch):
    monkeypatch.setenv("VIRTUALTOOLS_CACHE_DIR", str(tmp_path / "x"))
    assert vte.cache_dir() == tmp_path / "x"
    assert vte.cache_dir(tmp_path / "y") == tmp_path / "y"
