"""The native port's stepping against the JS core's, to the last bit (issue #27, first step).

Every distinct human placement on SeeSaw in the reference data (legal or not: the stepping does
not ask) is built and stepped for 20 s on the original clock, no rules, by the JS core
(native/reference.mjs: the core's own space builder on the patched chipmunk-js with the fdlibm
sine, as dist/vtcore.js bundles it) and by the extension; the final position, angle and
velocities of every dynamic body must have the same f64 bit patterns.
"""

from __future__ import annotations

import csv
import json
import os
import random
import struct
import subprocess
from pathlib import Path

import pytest

from virtualtools import load_level
from virtualtools.world import native
from virtualtools.world.bridge import node_executable
from virtualtools.world.files import find_level_files

pytestmark = [pytest.mark.fidelity, pytest.mark.slow]

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = ROOT / "native" / "reference.mjs"
LEVEL = "SeeSaw"


def bits(x: float) -> str:
    return struct.pack(">d", x).hex()


def thaw(o):
    if hasattr(o, "items"):
        return {k: thaw(v) for k, v in o.items()}
    if isinstance(o, list | tuple):
        return [thaw(v) for v in o]
    return o


def js_final_states(level, placements, max_time=20.0, trace=False):
    """The JS core's final states (hex bits) for each placement, from native/reference.mjs."""
    req = {"level": thaw(level.engine_payload()[1]), "placements": placements, "maxTime": max_time, "trace": trace}
    out = subprocess.run(
        [node_executable(), str(REFERENCE)], input=json.dumps(req), capture_output=True, text=True, cwd=ROOT
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)["results"]


def as_bits(rows):
    return [[r[0]] + [bits(v) for v in r[1:]] for r in rows]


@pytest.fixture(scope="module")
def seesaw(tool_games):
    if not native.available():
        pytest.skip("the native extension vtnative is not built (make native)")
    if not (ROOT / "node_modules" / "esbuild").exists():
        pytest.skip("needs node_modules (make setup) for the JS reference")
    with open(tool_games / "reference" / "replay_reference.csv") as f:
        rows = [r for r in csv.DictReader(f) if r["level_json"] == LEVEL]
    placements = sorted({(r["tool"], float(r["x"]), float(r["y"])) for r in rows})
    return load_level(tool_games / "levels" / "Original" / f"{LEVEL}.json"), [list(p) for p in placements]


def test_seesaw_human_placements_end_bit_identical(seesaw):
    level, placements = seesaw
    assert len(placements) == 789  # 785 legal, 4 the reference calls illegal
    js = js_final_states(level, placements)
    nat = native.NativeLevel(level)
    differ = []
    for (tool, x, y), ref in zip(placements, js, strict=True):
        mine = as_bits(nat.run(tool, (x, y)))
        if mine != ref["final"]:
            differ.append((tool, x, y))
    assert differ == [], f"{len(differ)} of {len(placements)} placements differ, first {differ[:5]}"


def test_every_world_step_is_bit_identical_on_a_few_placements(seesaw):
    # The trajectory, not only its end: every body after every one of the 200 world steps.
    level, placements = seesaw
    few = placements[:: len(placements) // 6][:6]
    js = js_final_states(level, few, trace=True)
    nat = native.NativeLevel(level)
    for (tool, x, y), ref in zip(few, js, strict=True):
        mine = [as_bits(frame) for frame in nat.trace(tool, (x, y))]
        assert len(mine) == len(ref["trace"]) == 200
        for k, (a, b) in enumerate(zip(mine, ref["trace"], strict=True)):
            assert a == b, f"{tool} at ({x}, {y}): world step {k + 1} differs"


# VT_NATIVE_ALL=1 checks every distinct human placement of every level (6,400; minutes).
PER_LEVEL = None if os.environ.get("VT_NATIVE_ALL") == "1" else 8


def test_every_level_on_a_sample_of_its_human_placements(tool_games):
    # Compounds (Catapult, FridgeMagnet), dynamic containers (Falling_A/B), blocks, goals.
    if not native.available():
        pytest.skip("the native extension vtnative is not built (make native)")
    with open(tool_games / "reference" / "replay_reference.csv") as f:
        rows = list(csv.DictReader(f))
    files = find_level_files([tool_games / "levels"])
    assert len(files) == 21
    differ = []
    total = 0
    for name, path in sorted(files.items()):
        placements = sorted({(r["tool"], float(r["x"]), float(r["y"])) for r in rows if r["level_json"] == name})
        if PER_LEVEL is not None:
            placements = random.Random(name).sample(placements, min(PER_LEVEL, len(placements)))
        level = load_level(path)
        js = js_final_states(level, [list(p) for p in placements])
        nat = native.NativeLevel(level)
        for (tool, x, y), ref in zip(placements, js, strict=True):
            total += 1
            if as_bits(nat.run(tool, (x, y))) != ref["final"]:
                differ.append((name, tool, x, y))
    assert differ == [], f"{len(differ)} of {total} placements differ, first {differ[:5]}"


def test_failing_placements_end_in_the_original_engines_recorded_state(tool_games):
    # Independent of node: the original engine's final state (reference/final_states.csv, the
    # published pipeline's own run) of every placement that fails, so ran the full 20 s, equals
    # the native port's x, y and angle of every body with ==. SeeSaw (729 placements); every
    # level (5,142) with VT_NATIVE_ALL=1.
    if not native.available():
        pytest.skip("the native extension vtnative is not built (make native)")
    with open(tool_games / "reference" / "final_states.csv") as f:
        rows = [r for r in csv.DictReader(f) if r["success"] == "False"]
    files = find_level_files([tool_games / "levels"])
    names = sorted(files) if PER_LEVEL is None else [LEVEL]
    checked = 0
    differ = []
    for name in names:
        nat = native.NativeLevel(load_level(files[name]))
        for r in (r for r in rows if r["level_json"] == name):
            ref = {}
            for item in r["state"].split():
                n, x, y, a = item.split(":")
                ref[n] = (float(x), float(y), float(a))
            got = {n: (x, y, a) for n, x, y, a, *_ in nat.run(r["tool"], (float(r["x"]), float(r["y"])))}
            checked += 1
            if got != ref:
                differ.append((name, r["tool"], r["x"], r["y"]))
    assert checked == (729 if PER_LEVEL is not None else 5142)
    assert differ == [], f"{len(differ)} of {checked} differ, first {differ[:5]}"


def test_nothing_placed_and_segments():
    if not native.available():
        pytest.skip("the native extension vtnative is not built (make native)")
    level = {
        "world": {
            "gravity": 200,
            "defaults": {"density": 1, "friction": 0.5, "elasticity": 0.5},
            "objects": {
                "Floor": {"type": "Poly", "density": 0, "vertices": [[0, 0], [0, 10], [600, 10], [600, 0]]},
                "Ball": {"type": "Ball", "density": 1, "position": [300, 100], "radius": 10},
            },
        },
        "tools": {"obj1": [[[-5, -5], [-5, 5], [5, 5], [5, -5]]]},
    }
    (name, x, y, a, vx, vy, w) = native.NativeLevel(level).run(None)[0]
    assert name == "Ball" and abs(y - 20) < 1 and abs(vy) < 1  # the ball came to rest on the floor
    level["world"]["objects"]["Rod"] = {"type": "Segment", "p1": [80, 250], "p2": [120, 250], "width": 4}
    rows = native.NativeLevel(level).run(None)
    (_, _, y, _, _, vy, _) = rows[1]
    assert rows[1][0] == "Rod" and abs(y - 12) < 1 and abs(vy) < 1  # the rod came to rest on the floor
