"""The native core's answers against the node worker's, to the last bit (issue #27).

The same requests go to the JS core (the node worker, dist/vtcore.js) and to the native core
(the vtnative extension), and every field of every answer must match: success, the reported
time, the minimum distance, the world steps run, the early stop, and the final (and, where
asked, every sampled) pose of every dynamic body as f64 bit patterns.

By default a sample of each level's human placements is checked; ``VT_NATIVE_ALL=1`` checks
every distinct human placement of the shared levels (6,400).
"""

from __future__ import annotations

import csv
import os
import random
import struct
from pathlib import Path

import pytest

import virtualtools
from virtualtools import load_level
from virtualtools.world import native
from virtualtools.world.bridge import engine

pytestmark = [pytest.mark.fidelity, pytest.mark.slow]

ALL = os.environ.get("VT_NATIVE_ALL") == "1"
SAMPLE = 30  # human placements per level by default


def bits(v):
    return None if v is None else struct.pack(">d", v).hex()


def key(r: dict) -> tuple:
    """Every field of a core result, floats as bit patterns."""
    if not r["legal"]:
        return (False, r["reason"], r.get("blocker"))
    out = [True, r["success"], bits(r["time"]), bits(r["min_distance"]), r["steps"], r["stopped_early"]]
    if "final" in r:
        out.append(tuple((f[0], *map(bits, f[1:])) for f in r["final"]))
    if "path" in r:
        p = r["path"]
        out.append(tuple(p["names"]))
        out.append(tuple(tuple(tuple(map(bits, s)) for s in frames) for frames in p["frames"]))
    return tuple(out)


def node_results(level, jobs, options):
    k, d = level.engine_payload()
    return engine().request("simulate", k, d, jobs=jobs, options=options)["results"]


@pytest.fixture(scope="module")
def placements(tool_games):
    if not native.available():
        pytest.skip("the native extension vtnative is not built (make native)")
    with open(tool_games / "reference" / "replay_reference.csv") as f:
        rows = list(csv.DictReader(f))
    out = {}
    for name in sorted({r["level_json"] for r in rows}):
        pl = sorted({(r["tool"], float(r["x"]), float(r["y"])) for r in rows if r["level_json"] == name})
        if not ALL:
            pl = random.Random(name).sample(pl, min(SAMPLE, len(pl)))
        (path,) = (tool_games / "levels").glob(f"*/{name}.json")
        out[name] = (load_level(path), pl)
    return out


def compare(level, pl, options, **kw):
    """(identical, differing cases) of the node worker and the native core on ``pl``."""
    js = node_results(level, [{"tool": t, "pos": [x, y]} for t, x, y in pl], options)
    nat = native.NativeLevel(level)
    differ = []
    for (t, x, y), a in zip(pl, js, strict=True):
        b = nat.simulate_core(t, (x, y), **kw)
        if key(a) != key(b):
            differ.append((t, x, y))
    return len(pl) - len(differ), differ


DEFAULT = {"maxTime": 20.0, "stopEarly": True, "recordPath": False, "finalState": True}


def test_human_placements_give_bit_identical_outcomes(placements):
    """Deterministic runs as the engine makes them (placement rule, early stop), every level."""
    total = same = 0
    differ = []
    for name, (level, pl) in placements.items():
        n, d = compare(level, pl, DEFAULT)
        total += len(pl)
        same += n
        differ += [(name, *c) for c in d]
    assert not differ, f"{same}/{total} identical; first differing: {differ[:5]}"
    assert total == (6400 if ALL else 21 * SAMPLE)


def level_files(tool_games):
    bundled = Path(virtualtools.__file__).parent / "levels"
    return sorted((tool_games / "levels").glob("*/*.json")) + sorted(bundled.rglob("*.json"))


@pytest.mark.parametrize("rule", ["chipmunk7", "exact"])
def test_placement_rule_is_identical_on_every_level(tool_games, rule):
    """Seeded random placements (some outside the world) on every shared and bundled level,
    and every human placement nudged by half a pixel each way (the contact edges)."""
    if not native.available():
        pytest.skip("the native extension vtnative is not built (make native)")
    with open(tool_games / "reference" / "replay_reference.csv") as f:
        rows = list(csv.DictReader(f))
    total = 0
    differ = []
    for path in level_files(tool_games):
        level = load_level(path)
        rng = random.Random(path.stem)
        tools = list(level.tools)
        pl = [(rng.choice(tools), rng.uniform(-5, 605), rng.uniform(-5, 605)) for _ in range(200 if ALL else 40)]
        human = sorted({(r["tool"], float(r["x"]), float(r["y"])) for r in rows if r["level_json"] == path.stem})
        if not ALL:
            human = rng.sample(human, min(10, len(human)))
        pl += [
            (t, x + dx, y + dy) for t, x, y in human for dx, dy in ((0, 0), (0.5, 0), (-0.5, 0), (0, 0.5), (0, -0.5))
        ]
        k, d = level.engine_payload()
        js = engine().request("legal", k, d, jobs=[{"tool": t, "pos": [x, y]} for t, x, y in pl], rule=rule)
        nat = native.NativeLevel(level)
        for (t, x, y), a in zip(pl, js["results"], strict=True):
            b = nat.check(t, (x, y), rule)
            if (a["legal"], a["reason"], a["object"]) != (b["legal"], b["reason"], b["object"]):
                differ.append((path.stem, t, x, y, a, b))
        total += len(pl)
    assert not differ, f"{total - len(differ)}/{total} identical; first differing: {differ[:3]}"


def test_full_runs_with_paths_are_bit_identical(placements):
    """No early stop, every 0.1 s sample of every body recorded: the path bit for bit."""
    opts = dict(DEFAULT, stopEarly=False, recordPath=True)
    differ = []
    for name, (level, pl) in placements.items():
        _, d = compare(level, pl[:5], opts, stop_early=False, path=True)
        differ += [(name, *c) for c in d]
    assert not differ, f"first differing: {differ[:5]}"


def test_no_action_and_short_horizons_are_bit_identical(placements):
    for name, (level, _) in placements.items():
        for max_time in (20.0, 3.05):
            opts = dict(DEFAULT, maxTime=max_time)
            (a,) = node_results(level, [{"tool": None, "pos": [0.0, 0.0]}], opts)
            b = native.NativeLevel(level).simulate_core(None, (0.0, 0.0), max_time=max_time)
            assert key(a) == key(b), (name, max_time)


NOISE_MODELS = [
    {"collision_direction": 0.2, "collision_elasticity": 0.2},
    {"position_static": 5.0, "position_moving": 5.0},
    {"gravity": 0.1, "object_density": 0.2, "object_friction": 0.2, "object_elasticity": 0.2},
    {
        "collision_direction": 0.3,
        "collision_elasticity": 0.1,
        "position_static": 2.0,
        "position_moving": 3.0,
        "gravity": 0.05,
        "object_density": 0.1,
        "object_friction": 0.1,
        "object_elasticity": 0.1,
    },
]


def test_noisy_runs_are_bit_identical_on_every_level(tool_games):
    """Seeded noisy simulations (every noise source, alone and together) of seeded random
    legal placements and of the no-action run on every shared and bundled level, with early
    stop and without (paths recorded): the generator's draws, V8's log, the perturbed
    geometry and the noisy collisions all reproduce the JS core's bits."""
    if not native.available():
        pytest.skip("the native extension vtnative is not built (make native)")
    total = 0
    differ = []
    for path in level_files(tool_games):
        level = load_level(path)
        nat = native.NativeLevel(level)
        rng = random.Random(path.stem)
        tools = list(level.tools)
        jobs = []
        while len(jobs) < (30 if ALL else 3):
            t, x, y = rng.choice(tools), rng.uniform(5, 595), rng.uniform(5, 595)
            if nat.check(t, (x, y))["legal"]:
                jobs.append({"tool": t, "pos": [x, y], "noise": rng.choice(NOISE_MODELS), "seed": rng.randrange(2**32)})
        jobs.append({"tool": None, "pos": [0.0, 0.0], "noise": NOISE_MODELS[3], "seed": 7})
        for stop, rec in ((True, False), (False, True)):
            opts = dict(DEFAULT, stopEarly=stop, recordPath=rec)
            for j, a in zip(jobs, node_results(level, jobs, opts), strict=True):
                b = nat.simulate_core(j["tool"], j["pos"], stop_early=stop, path=rec, noise=j["noise"], seed=j["seed"])
                if key(a) != key(b):
                    differ.append((path.stem, j))
            total += len(jobs)
    assert not differ, f"{total - len(differ)}/{total} identical; first differing: {differ[:3]}"


def test_the_native_core_is_the_default_and_vt_engine_node_selects_the_worker(monkeypatch):
    if not native.available():
        pytest.skip("the native extension vtnative is not built (make native)")
    monkeypatch.delenv("VT_ENGINE", raising=False)
    assert isinstance(native.engine(), native.NativeEngine)
    monkeypatch.setenv("VT_ENGINE", "node")
    assert native.engine() is engine()


def test_native_interrupts_and_timeouts_keep_their_guarantees(monkeypatch):
    """A signal handler's exception ends a native batch within 16 world steps, a timeout is an
    EngineError naming it, and later calls answer exactly as the node worker does."""
    import signal
    import time

    import test_interrupts as ti

    from virtualtools import EngineError, simulate_many

    if not native.available():
        pytest.skip("the native extension vtnative is not built (make native)")
    monkeypatch.setenv("VT_ENGINE", "node")
    expected = ti.probe()
    monkeypatch.delenv("VT_ENGINE")
    assert isinstance(native.engine(), native.NativeEngine)
    assert ti.probe() == expected
    t0 = time.monotonic()
    ti.interrupt_with_sigalrm(ti.long_batch)
    assert time.monotonic() - t0 < 5
    assert ti.probe() == expected
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        ti.interrupt_with_keyboard(ti.long_batch)
    finally:
        signal.signal(signal.SIGINT, old)
    assert ti.probe() == expected
    t0 = time.monotonic()
    with pytest.raises(EngineError, match="timeout of 0.5 s"):
        simulate_many(ti.level(), ti.LONG, max_time=600, stop_early=False, timeout=0.5)
    assert time.monotonic() - t0 < 3
    assert ti.probe() == expected
