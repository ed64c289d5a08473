"""The level editor as a lab meets it, in Chromium on a real ``vtools edit``: a level built by
mouse and keyboard only, tried, fixed from the validator's message, saved; the saved file
passes ``vtools check`` and Python solves it with the placement kept in the page."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from editorproc import EditorProcess, click_world, drag_world, open_editor, settled, world_point
from participants import CHROMIUM, FLAGS

from virtualtools import load_level, simulate
from virtualtools.levels import SUITE_DIR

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


@pytest.fixture
def editor(tmp_path):
    srv = EditorProcess(tmp_path).start()
    yield srv
    srv.stop()


def set_field(page, selector: str, value: str) -> None:
    """Type into a field and leave it (its change is one edit)."""
    page.fill(selector, value)
    page.press(selector, "Tab")


def test_a_level_built_by_mouse_and_keyboard_is_checked_and_solved_in_python(editor, browser, tmp_path):
    errors: list[str] = []
    page = open_editor(browser, editor.url, errors)
    page.select_option("#snap", "5")  # every point the mouse gives lands on the 5-px grid
    page.click("#scene")  # the keyboard's focus on the page, not on a field
    # A static ledge, dragged as a rectangle in polygon mode.
    page.keyboard.press("p")
    drag_world(page, (20, 320), (320, 300))
    # A polygon is kept convex as it is drawn: a vertex that would dent it is refused.
    page.keyboard.press("p")
    for x, y in [(400, 400), (500, 400), (500, 500), (450, 420)]:
        click_world(page, x, y)
    assert "vertex refused" in page.text_content("#status")
    page.keyboard.press("Escape")
    # The ball on the ledge, red; a cup; a no-placement block.
    page.keyboard.press("b")
    click_world(page, 300.8, 336.2)
    set_field(page, "#f-color", "red")
    page.keyboard.press("u")
    drag_world(page, (360, 120), (480, 10))
    page.keyboard.press("k")
    drag_world(page, (100, 250), (250, 150))
    page.select_option("#g-type", "SpecificInGoal")
    page.select_option("#g-goal", "Container")
    page.select_option("#g-obj", "Ball")
    set_field(page, "#g-duration", "3")
    # Three tools: the default square, a bar typed in, a triangle clicked in its box.
    for _ in range(3):
        page.click("#add-tool")
    set_field(page, "#tool-1-text", "-40, -5\n-40, 5\n40, 5\n40, -5")
    page.click("#tool-2-draw")  # what is drawn replaces the square
    box = page.locator("#tool-2").bounding_box()
    for x, y in [(-20, -20), (0, 20), (20, -20)]:
        page.mouse.click(box["x"] + (x + 45) / 90 * box["width"], box["y"] + (45 - y) / 90 * box["height"])
    page.click("#tool-2-draw")
    settled(page)
    assert page.get_attribute("#verdict", "class") == "good", page.text_content("#verdict")
    doc = json.loads(page.evaluate("Editor.S.text"))
    assert doc["tools"]["obj3"] == [[[-20, -20], [0, 20], [20, -20]]]  # clockwise, as drawn
    assert doc["world"]["objects"]["Ball"]["position"] == [300, 335]
    # A counter-clockwise ledge typed in: the validator names it, its fix puts it right.
    page.click("#scene")  # after the panels, the keyboard again
    page.keyboard.press("Escape")
    page.keyboard.press("v")
    click_world(page, 100, 310)
    assert page.input_value("#f-name") == "Poly"
    set_field(page, "#f-vertices", "20, 300\n320, 300\n320, 320\n20, 320")
    settled(page)
    verdict = page.text_content("#verdict")
    assert "counter-clockwise" in verdict and "world.objects.Poly.vertices" in verdict
    page.click("#verdict-fix")
    settled(page)
    assert page.get_attribute("#verdict", "class") == "good", page.text_content("#verdict")
    # Undo and redo go through the fix and back.
    fixed = page.evaluate("Editor.S.text")
    page.click("#scene")
    page.keyboard.press("Control+z")
    page.keyboard.press("Control+Shift+z")
    assert page.evaluate("Editor.S.text") == fixed
    # Try it: the placement rule as the pointer moves, then a run on the game's core.
    page.select_option("#speed", "10")
    page.click("#try")
    page.click("#try-obj1")
    page.mouse.move(*world_point(page, 170, 200))
    assert "blocked by Block" in page.text_content("#hover")
    page.mouse.move(*world_point(page, 290, 450))
    assert page.text_content("#hover").endswith("legal")
    click_world(page, 290, 450)
    page.wait_for_function("document.querySelector('#try-result').textContent.includes('success')", timeout=30000)
    in_page = page.evaluate("Trial.last()")
    page.click("#keep")
    page.click("#no-action")
    page.wait_for_function("document.querySelector('#try-result').textContent.includes('no success')", timeout=60000)
    # Saved into the level folder, then checked and solved outside the page.
    page.fill("#name", "BallLedge")
    page.click("#save")
    page.wait_for_function("document.querySelector('#status').textContent.startsWith('saved BallLedge.json')")
    text = page.evaluate("Editor.S.text")
    assert not errors
    page.close()
    saved = tmp_path / "BallLedge.json"
    assert saved.read_text(encoding="utf-8") == text  # what the page held, byte for byte
    check = subprocess.run(
        [sys.executable, "-m", "virtualtools.cli", "check", str(saved), "--step", "60"], capture_output=True, text=True
    )
    assert check.returncode == 0, check.stdout + check.stderr
    level = load_level(saved)
    (solution,) = level.meta["solutions"]
    assert solution == {"tool": "obj1", "position": [290, 450]}
    outcome = simulate(level, solution["tool"], tuple(solution["position"]))
    assert outcome.success and in_page["success"]  # the same outcome in the page and in Python


def test_an_ab_variant_is_a_marked_copy(editor, browser, tmp_path):
    errors: list[str] = []
    (tmp_path / "Ramp_A.json").write_bytes((SUITE_DIR / "Ledge.json").read_bytes())
    page = open_editor(browser, editor.url, errors)
    page.select_option("#levels", "Ramp_A")
    page.click("#open")
    page.wait_for_function("Editor.S.name === 'Ramp_A'")
    page.click("#variant")
    page.wait_for_function("Editor.S.name === 'Ramp_B'")
    a, b = load_level(tmp_path / "Ramp_A.json"), load_level(tmp_path / "Ramp_B.json")
    assert a.meta["pair"] == "Ramp_B" and b.meta["pair"] == "Ramp_A"
    assert a.content_hash() == b.content_hash()  # a copy: the physics is the same until changed
    assert not errors
    page.close()
