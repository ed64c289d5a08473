"""The engine speed patches (js/enginepatch.mjs) change no result: the patched core and the
core on chipmunk-js exactly as published (dist/vtcore-stock.js) run the same placements to the
same bits, with and without noise. (The full replay in test_fidelity.py runs the patched core
against the original engine's recorded final states as well.)"""

from __future__ import annotations

import csv
import json
import subprocess
from pathlib import Path

import pytest

from virtualtools import load_level
from virtualtools.levels import SUITE_DIR
from virtualtools.world.bridge import JS_DIR, Engine, bundle_path, engine, node_executable

SUITE = SUITE_DIR
FULL_RUN = {"stopEarly": False, "finalState": True}
NOISES = [
    {"collision_direction": 0.2, "collision_elasticity": 0.2},
    {
        "position_moving": 5.0,
        "position_static": 2.0,
        "gravity": 0.1,
        "object_density": 0.1,
        "object_friction": 0.1,
        "object_elasticity": 0.1,
    },
]


@pytest.fixture(scope="module")
def stock():
    eng = Engine(bundle=bundle_path(stock=True))
    yield eng
    eng.close()


def run(eng, level, jobs, options=FULL_RUN):
    key, d = level.engine_payload()
    return eng.request("simulate", level_key=key, level_dict=d, jobs=jobs, options=options)["results"]


def suite_jobs(path: Path) -> list[dict]:
    meta = json.loads(path.read_text())["meta"]
    placements = meta["solutions"] + meta.get("fragile_solutions", []) + meta["failures"]
    return [{"tool": p["tool"], "pos": p["position"]} for p in placements]


def test_the_bundles_say_which_engine_they_carry(stock):
    assert "patches" in engine().request("hello")["engine"]
    assert stock.request("hello")["engine"] == "chipmunk-js 6.1.1"


@pytest.mark.parametrize("path", sorted(SUITE.glob("*.json")), ids=lambda p: p.stem)
def test_patched_and_stock_engines_agree_to_the_bit_on_the_suite(path, stock):
    level = load_level(path)
    jobs = suite_jobs(path) + [{"tool": None, "pos": [0, 0]}]
    assert run(engine(), level, jobs) == run(stock, level, jobs)
    noisy = [dict(j, noise=n, seed=s) for j in jobs[:6] for s, n in enumerate(NOISES)]
    assert run(engine(), level, noisy) == run(stock, level, noisy)


def test_patched_and_stock_engines_agree_on_human_placements(tool_games, stock):
    with open(tool_games / "reference" / "replay_reference.csv") as f:
        rows = list(csv.DictReader(f))
    by_level: dict[str, list[dict]] = {}
    for r in rows:
        if r["eps_legal"] == "True" and len(by_level.setdefault(r["level_json"], [])) < 6:
            by_level[r["level_json"]].append({"tool": r["tool"], "pos": [float(r["x"]), float(r["y"])]})
    files = {p.stem: p for p in (tool_games / "levels").glob("*/*.json")}
    assert len(by_level) == 21
    for name, jobs in by_level.items():
        level = load_level(files[name])
        assert run(engine(), level, jobs) == run(stock, level, jobs), name
        # The fast paths stop at the same step on both.
        assert run(engine(), level, jobs, {}) == run(stock, level, jobs, {}), name


def test_a_patch_that_no_longer_matches_the_engine_fails_the_build():
    script = (
        "import { patchEngine } from './enginepatch.mjs';"
        "try { patchEngine('var x = 1;'); console.log('patched'); } catch (e) { console.log(e.message); }"
    )
    out = subprocess.run(
        [node_executable(), "--input-type=module", "-e", script], cwd=JS_DIR, capture_output=True, text=True, check=True
    ).stdout
    assert "expected 1 match(es), found 0" in out
