"""The same core, unchanged, in a real browser (Debian's chromium through Playwright): the
bundle loaded into a blank page gives exactly the outcomes the Python path gives."""

from __future__ import annotations

import csv
import json
import random
import shutil

import pytest

from handmade import cup, make_level
from virtualtools import load_level, simulate
from virtualtools.world import check_placement
from virtualtools.world.bridge import bundle_path

pytestmark = pytest.mark.browser

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]


@pytest.fixture(scope="module")
def page():
    if CHROMIUM is None:
        pytest.skip("Debian's chromium is not installed (make setup installs it)")
    sync_api = pytest.importorskip("playwright.sync_api")
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        pg = browser.new_page()
        pg.goto("about:blank")
        pg.add_script_tag(content=bundle_path().read_text())
        yield pg
        browser.close()


def in_browser(page, level, jobs):
    return page.evaluate(
        """([level, jobs]) => {
            const L = VTCore.prepareLevel(level);
            return jobs.map(([tool, x, y]) => {
                const r = VTCore.simulate(L, tool, [x, y], {});
                return [r.legal, r.success, r.time === undefined ? null : r.time, r.min_distance === undefined ? null : r.min_distance];
            });
        }""",
        [json.loads(level.to_json()), jobs],
    )


def python_path(level, jobs):
    out = []
    for tool, x, y in jobs:
        o = simulate(level, tool, (x, y), path=False)
        out.append([o.legal, o.success, o.time, o.min_distance])
    return out


def test_a_handmade_level_gives_the_same_outcomes(page):
    level = make_level(
        {
            "Cup": cup(400, 500, 100),
            "Ball": {"type": "Ball", "color": "red", "density": 1, "position": [300, 300], "radius": 15},
        },
        {"type": "SpecificInGoal", "goal": "Cup", "obj": "Ball", "duration": 1},
    )
    jobs = [["obj1", 290.0, 330.0], ["obj2", 450.0, 200.0], ["obj3", 100.0, 100.0], ["obj1", 300.0, 300.0]]
    assert in_browser(page, level, jobs) == python_path(level, jobs)


def test_twenty_reference_placements_match_to_the_bit(page, tool_games):
    with open(tool_games / "reference" / "replay_reference.csv") as f:
        rows = [r for r in csv.DictReader(f) if r["eps_legal"] == "True"]
    rng = random.Random(7)
    succ = rng.sample([r for r in rows if r["js_success"] == "True"], 10)
    fail = rng.sample([r for r in rows if r["js_success"] == "False"], 10)
    for r in succ + fail:
        level = load_level(next((tool_games / "levels").glob(f"*/{r['level_json']}.json")))
        jobs = [[r["tool"], float(r["x"]), float(r["y"])]]
        got = in_browser(page, level, jobs)
        assert got == python_path(level, jobs), r
        assert got[0][1] == (r["js_success"] == "True")


def test_the_placement_rule_is_the_same_in_the_browser(page, tool_games):
    # Integer placements around Prevention_B's falling Blocker, where Chipmunk 7's rule reports
    # contact across a gap along collinear edges: every verdict, reason and object as in Python.
    level = load_level(tool_games / "levels" / "Original" / "Prevention_B.json")
    jobs = [[t, float(x), float(y)] for t in ("obj1", "obj2") for x in range(440, 471) for y in range(340, 366)]
    got = page.evaluate(
        """([level, jobs]) => {
            const L = VTCore.prepareLevel(level);
            return jobs.map(([tool, x, y]) => {
                const r = VTCore.checkPlacement(L, tool, x, y);
                return [r.legal, r.reason, r.object];
            });
        }""",
        [json.loads(level.to_json()), jobs],
    )
    want = []
    for tool, x, y in jobs:
        r = check_placement(level, tool, (x, y))
        want.append([r.legal, r.reason.value if r.reason else None, r.blocker])
    assert got == want
    assert got[jobs.index(["obj1", 455.0, 358.0])] == [False, "overlap", "Blocker"]
