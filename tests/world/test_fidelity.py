"""The engine against the published experiment: every human placement replayed, success times,
and the final state of every distinct legal placement to the last bit."""

from __future__ import annotations

import csv
import os
from collections import defaultdict

import pandas as pd
import pytest

from virtualtools import load_level
from virtualtools import simulate_many as simulate_many_
from virtualtools.experiment.humans import EXACT_FLOATS
from virtualtools.experiment.replay import LAUNCH_SWAP, read_humans, replay_humans
from virtualtools.world import native
from virtualtools.world.executors import ProcessPool


def simulate_many(*args, **kw):
    """The batch API with every body's final pose returned (these tests compare them)."""
    return simulate_many_(*args, final_state=True, **kw)


pytestmark = [pytest.mark.fidelity, pytest.mark.slow]


@pytest.fixture(scope="module", params=["native", "node"])
def core(request):
    """Every test here runs on both implementations of the engine (issue #27): the native core
    and the node worker (the JS core). The pool is made here, under ``VT_ENGINE``, so that its
    workers run on the implementation under test."""
    if request.param == "native" and not native.available():
        pytest.skip("the native extension vtnative is not built (make native): the node core is tested alone")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("VT_ENGINE", request.param)
        pool = ProcessPool(2)
        try:
            assert list(pool.map(os.getenv, ["VT_ENGINE"])) == [request.param]
            yield pool
        finally:
            pool.close()


@pytest.fixture(scope="module")
def replay(tool_games, core):
    humans = read_humans(tool_games / "data" / "original_levels" / "humans" / "FullGameSuccessData.csv")
    dirs = [tool_games / "levels" / "Original", tool_games / "levels" / "Fork"]
    return replay_humans(humans, dirs, trial_map=LAUNCH_SWAP, executor=core)


def test_replay_reproduces_the_recorded_outcomes(replay):
    assert replay.total == 6547
    # Every one, with no exception: the Chipmunk 7 placement rule also gives Prevention_B obj1
    # at (455, 358), which exact geometry calls legal (its edge is 2 px below the Blocker and on
    # the line of the Blocker's side) and which would succeed at 6.3 s.
    diffs = replay.disagreements()
    assert [(d.subject, d.trial, d.tool, d.x, d.y) for d in diffs.itertuples()] == []
    assert replay.agreement == 6547


def test_success_times_match_the_original_engine(replay, tool_games):
    # One human row is logged twice (Subj_33, Shafts_B); compare each distinct record once.
    ref = pd.read_csv(tool_games / "reference" / "replay_reference.csv", **EXACT_FLOATS).drop_duplicates(
        ["subject", "human_trial", "attempt"]
    )
    rows = replay.rows.drop_duplicates(["subject", "trial", "attempt"])
    merged = rows.merge(
        ref,
        left_on=["subject", "trial", "attempt", "tool", "x", "y"],
        right_on=["subject", "human_trial", "attempt", "tool", "x", "y"],
        validate="one_to_one",
    )
    assert len(merged) == len(rows) == len(ref) == 6546
    # The reference simulates placements its own checker calls illegal; compare where legal.
    legal = merged[merged["eps_legal"]]
    assert (legal["engine_success"] == legal["js_success"]).all()
    won = merged[merged["js_success"] & merged["engine_success"]]
    # All 1,271 distinct successes of the original JS engine but two illegal placements: Gap
    # obj1 (320, 285), which its own checker rejects too, and Prevention_B obj1 (455, 358),
    # which only Chipmunk 7's rule rejects (the recorded outcome is a failure).
    assert len(won) == 1269
    mine = won["engine_time"].map(lambda t: f"{t:.2f}")
    theirs = won["js_time"].map(lambda t: f"{t:.2f}")
    assert (mine == theirs).all(), won[mine != theirs][["trial", "tool", "x", "y", "engine_time", "js_time"]]


def test_final_states_are_bit_identical(tool_games, core):
    by_level = defaultdict(list)
    with open(tool_games / "reference" / "final_states.csv") as f:
        for row in csv.DictReader(f):
            by_level[row["level_json"]].append(row)
    assert sum(map(len, by_level.values())) == 6379
    identical = 0
    misses = []
    for name, rows in sorted(by_level.items()):
        path = next(p for p in (tool_games / "levels").glob(f"*/{name}.json"))
        level = load_level(path)
        outcomes = simulate_many(
            level, [(r["tool"], (float(r["x"]), float(r["y"]))) for r in rows], executor=core, stop_early=False
        )
        for r, o in zip(rows, outcomes):
            want = {}
            for item in r["state"].split():
                obj, x, y, a = item.rsplit(":", 3)
                want[obj] = (float(x), float(y), float(a))
            if o.final_state == want and o.success == (r["success"] == "True"):
                identical += 1
            else:
                misses.append((name, r["tool"], r["x"], r["y"]))
    assert identical == 6379, misses[:10]
