"""The jsPsych plugin: its own tests (Jest with jsPsych's test utilities, run here), and the
example timeline of the paper's procedure played in Debian's chromium against a real server."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest
from serverproc import ServerProcess
from test_e2e import CHROMIUM, FLAGS, PRACTICE, TOOL_INDEX

from virtualtools import load_level, simulate
from virtualtools.web.experiment import SUITE
from virtualtools.world.bridge import node_bin_dir

ROOT = Path(__file__).resolve().parents[2]
JEST = ROOT / "node_modules" / "jest" / "bin" / "jest.js"
VENDOR = ROOT / "src" / "virtualtools" / "web" / "static" / "jspsych" / "vendor" / "jspsych.js"


def test_the_plugin_passes_its_jest_tests():
    if not JEST.exists():
        pytest.skip("jest is not installed (make setup runs npm ci)")
    env = {**os.environ, "PATH": node_bin_dir() + os.pathsep + os.environ.get("PATH", "")}
    r = subprocess.run(
        ["node", str(JEST), "--ci", "--colors=false"], cwd=ROOT, env=env, capture_output=True, text=True, timeout=300
    )
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert "failed" not in r.stderr.split("Tests:")[-1]


def solution(name):
    if name in PRACTICE:
        return PRACTICE[name]
    s = load_level(SUITE / f"{name}.json").extra["meta"]["solutions"][0]
    return s["tool"], round(s["position"][0]), round(s["position"][1])


@pytest.mark.browser
@pytest.mark.slow
def test_the_example_timeline_runs_the_papers_procedure_in_chromium(tmp_path):
    if CHROMIUM is None:
        pytest.skip("Debian's chromium is not installed (make setup installs it)")
    if not VENDOR.exists():
        pytest.skip("jsPsych is not copied into static/jspsych/vendor (make setup does it)")
    sync_api = pytest.importorskip("playwright.sync_api")
    cfg = {
        "name": "jspsych-example",
        "levels": [str(SUITE / f"{n}.json") for n in ("Bridge_A", "Bridge_B", "Ledge", "Ledge_B", "CupCart")],
        "playground": {"min_seconds": 0.5, "min_placements": 2},
        "practice": {"time_limit_s": 120},
        "time_limit_s": 120,
    }
    (tmp_path / "exp.json").write_text(json.dumps(cfg))
    server = ServerProcess(str(tmp_path / "x.db"), tmp_path / "exp.json").start()
    try:
        with sync_api.sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
            page = browser.new_page(viewport={"width": 1100, "height": 800})
            errors = []
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.goto(server.url + "/jspsych/example.html?speed=20")
            page.click("button:has-text('I agree')")
            page.click("button:has-text('Start')")
            placed = []

            def place(tool, x, y):
                page.wait_for_function("!!jsPsychVirtualTools.current")
                page.mouse.click(*page.evaluate(f"jsPsychVirtualTools.current.toolPoint({TOOL_INDEX[tool]})"))
                px, py = page.evaluate(f"jsPsychVirtualTools.current.clientPoint({x}, {y})")
                page.mouse.move(px, py)
                page.mouse.click(px, py)
                placed.append((tool, x, y))

            def next_level():
                page.wait_for_selector("#vt-next:not([disabled])", timeout=20000)
                before = page.evaluate("vtExample.jsPsych.data.get().count()")
                page.click("#vt-next")
                page.wait_for_function(f"vtExample.jsPsych.data.get().count() > {before}")

            place("obj1", 300, 400)
            page.click("#vt-reset")  # a placed tool runs until Reset, as in the original game
            place("obj2", 100, 450)
            shots = Path(os.environ.get("VTOOLS_SCREENSHOTS") or tmp_path)
            next_level()
            for _ in range(2 + 3):  # two practice levels, three main levels
                page.wait_for_function("!!jsPsychVirtualTools.current")
                name = page.evaluate("vtExample.jsPsych.getCurrentTrial().level_name")
                place(*solution(name))
                if name not in PRACTICE and not (shots / "jspsych-level.png").exists():
                    page.wait_for_timeout(1500)  # the physics at speed 20 reaches the goal
                    page.screenshot(path=str(shots / "jspsych-level.png"))
                next_level()
            page.click("button:has-text('Finish')")
            page.wait_for_function("vtExample.done === true")
            data = page.evaluate("vtExample.data")
            records = page.evaluate("JSON.parse(localStorage.getItem('vt-jspsych-records'))")
            browser.close()
        assert not errors, errors
    finally:
        server.stop()

    trials = [d for d in data if d.get("stage") in ("playground", "practice", "main")]
    assert [d["stage"] for d in trials] == ["playground", "practice", "practice", "main", "main", "main"]
    assert [d["level"] for d in trials[:3]] == ["Playground", "Practice_1", "Practice_2"]
    mains = [d["level"] for d in trials[3:]]
    # The paper's design: CupCart and one of each pair.
    assert "CupCart" in mains and len({n.split("_")[0] for n in mains}) == 3
    attempts = [(d["level"], a["tool"], a["x"], a["y"], a["success"]) for d in trials for a in d["attempts"]]
    assert [a[1:4] for a in attempts] == [tuple(p) for p in placed]
    for name, tool, x, y, success in attempts:
        path = SUITE / f"{name}.json" if (SUITE / f"{name}.json").exists() else None
        if path is None:
            continue  # the playground and practice levels ship with the web package
        assert success == simulate(load_level(path), tool, (x, y), final_state=False).success
    assert all(d["solved"] for d in trials[1:]) and trials[0]["n_attempts"] == 2
    # Every placement was reported as it happened (to localStorage here).
    assert [(r["level"], r["tool"], r["x"], r["y"]) for r in records if r["type"] == "placement"] == [
        a[:4] for a in attempts
    ]
