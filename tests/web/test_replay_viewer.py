"""The replay viewer as an analyst meets it: it fits the window at common laptop sizes, an error
looks like one and clears the stale scene, and published human data is replayed on the files
people played (the release's Launch swap, on by default)."""

from __future__ import annotations

import csv
import json

import pytest
from participants import CHROMIUM, FLAGS
from serverproc import ServerProcess

from virtualtools import load_level, simulate

pytestmark = [pytest.mark.browser, pytest.mark.slow]


@pytest.fixture(scope="module")
def browser():
    if CHROMIUM is None:
        pytest.skip("Debian's chromium is not installed (make setup installs it)")
    sync_api = pytest.importorskip("playwright.sync_api")
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        yield b
        b.close()


@pytest.fixture(scope="module")
def release_server(tool_games, tmp_path_factory):
    """A server whose levels are the published release's files (Launch_A.json, Launch_B.json, ...)."""
    d = tmp_path_factory.mktemp("release")
    cfg = {"name": "release", "levels": [str(tool_games / "levels" / "Original")]}
    (d / "release.json").write_text(json.dumps(cfg))
    srv = ServerProcess(str(d / "r.db"), d / "release.json").start()
    yield srv
    srv.stop()


@pytest.mark.parametrize("size", [(1280, 800), (1366, 768)])
def test_the_viewer_fits_the_window(release_server, browser, size):
    page = browser.new_page(viewport={"width": size[0], "height": size[1]})
    page.goto(release_server.url + "/replay?level=Basic&tool=obj1&x=90&y=400")
    page.wait_for_selector("#scene")
    box = page.locator("#scene").bounding_box()
    assert box["x"] + box["width"] <= size[0] and box["y"] + box["height"] <= size[1], box
    assert box["width"] > 0.5 * size[0]  # and it uses the room it has
    page.close()


def test_an_error_looks_like_one_and_clears_the_scene(release_server, browser, tmp_path):
    page = browser.new_page(viewport={"width": 1280, "height": 800})
    page.goto(release_server.url + "/replay?level=Basic&tool=obj1&x=90&y=400")
    page.wait_for_selector("#scene")
    bad = tmp_path / "bad.csv"
    bad.write_text("Trial,Tool,PosX,PosY\nNoSuchLevel,obj1,1,2\n")
    page.set_input_files("#file", str(bad))
    page.select_option("#list", "0")
    page.wait_for_selector("#outcome.error")
    assert "NoSuchLevel" in page.text_content("#outcome") and page.locator("#scene").count() == 0
    wrong = tmp_path / "wrong.csv"
    wrong.write_text("Level,Where\nBasic,1\n")
    page.set_input_files("#file", str(wrong))
    page.wait_for_function("document.querySelector('#outcome').textContent.includes('wrong.csv')")
    assert page.get_attribute("#outcome", "class") == "error"
    page.close()


def test_published_data_is_replayed_on_the_files_people_played(release_server, browser, tool_games, tmp_path):
    rows = [
        r for r in csv.DictReader(open(tool_games / "data" / "original_levels" / "humans" / "FullGameSuccessData.csv"))
    ]
    a = load_level(tool_games / "levels" / "Original" / "Launch_A.json")
    b = load_level(tool_games / "levels" / "Original" / "Launch_B.json")
    # Trial Launch_A rows whose outcome differs between the two files: they tell the files apart.
    telling = []
    for r in rows:
        if r["Trial"] != "Launch_A":
            continue
        pos = (float(r["PosX"]), float(r["PosY"]))
        if simulate(a, r["Tool"], pos).success != simulate(b, r["Tool"], pos).success:
            telling.append(r)
        if len(telling) == 8:
            break
    assert len(telling) == 8
    f = tmp_path / "published.csv"
    with open(f, "w", newline="") as out:
        w = csv.DictWriter(out, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(telling)
    page = browser.new_page(viewport={"width": 1280, "height": 800})
    page.goto(release_server.url + "/replay?speed=20")
    page.set_input_files("#file", str(f))
    for swap in (True, False):
        if not swap:
            page.uncheck("#swap")
        agree = 0
        for i, r in enumerate(telling):
            page.evaluate("vtReplay.outcome = null")
            page.select_option("#list", str(i))
            page.wait_for_function("vtReplay.outcome !== null")
            agree += page.evaluate("vtReplay.outcome") == (r["SuccessPlace"] == "True")
        assert agree == (len(telling) if swap else 0), (swap, agree)
    assert "played on Launch_B.json" not in page.text_content("#what")  # swap off now
    page.close()
