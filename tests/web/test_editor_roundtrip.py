"""Every shared and bundled level opens in the editor and saves back byte for byte; an edit
undone leaves the text as it was; an edit is written in the file's own layout."""

from __future__ import annotations

import shutil

import pytest
from editorproc import EditorProcess, open_editor, settled
from participants import CHROMIUM, FLAGS

from virtualtools.levels import SUITE_DIR
from virtualtools.web.experiment import BUNDLED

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


def round_trip(browser, files, folder):
    """Copy ``files`` (name -> path) into ``folder``, open and save each in the editor; the
    names whose saved bytes differ from the original's."""
    for name, path in files.items():
        shutil.copyfile(path, folder / f"{name}.json")
    srv = EditorProcess(folder).start()
    errors: list[str] = []
    try:
        page = open_editor(browser, srv.url, errors)
        differ = []
        for name, path in files.items():
            page.evaluate("(n) => vtEditor.openLevel(n)", name)
            page.wait_for_function("(n) => Editor.S.name === n", arg=name)
            settled(page)
            assert page.get_attribute("#verdict", "class") == "good", (name, page.text_content("#verdict"))
            assert page.evaluate("(n) => vtEditor.save(n, true)", name), page.text_content("#status")
            if (folder / f"{name}.json").read_bytes() != path.read_bytes():
                differ.append(name)
        page.close()
    finally:
        srv.stop()
    assert not errors
    return differ


def test_every_bundled_level_round_trips(browser, tmp_path):
    files = {p.stem: p for p in sorted(SUITE_DIR.glob("*.json"))}
    files |= {f"exp-{p.stem}": p for p in sorted(BUNDLED.glob("*.json"))}
    assert len(files) > 30
    assert round_trip(browser, files, tmp_path) == []


def test_every_shared_level_round_trips(browser, tool_games, tmp_path):
    files = {f"{p.parent.name}-{p.stem}": p for p in sorted((tool_games / "levels").rglob("*.json"))}
    if not files:
        pytest.skip(f"no level files under {tool_games / 'levels'}")
    assert round_trip(browser, files, tmp_path) == []


def test_an_undone_edit_leaves_the_text_and_an_edit_keeps_the_layout(browser, tmp_path):
    original = SUITE_DIR / "Ledge.json"
    shutil.copyfile(original, tmp_path / "Ledge.json")
    srv = EditorProcess(tmp_path, "Ledge.json").start()
    errors: list[str] = []
    try:
        page = open_editor(browser, srv.url, errors)
        page.wait_for_function("Editor.S.name === 'Ledge'")
        first = page.evaluate("Editor.S.text")
        assert first == original.read_text(encoding="utf-8")
        page.evaluate("Editor.select('Ball')")
        page.click("#scene", position={"x": 5, "y": 5})  # focus; a click on the wall selects it
        page.evaluate("Editor.select('Ball')")
        page.keyboard.press("ArrowRight")
        moved = page.evaluate("Editor.S.text")
        assert moved != first
        page.keyboard.press("Control+z")
        assert page.evaluate("Editor.S.text") == first
        page.keyboard.press("Control+y")
        assert page.evaluate("Editor.S.text") == moved
        page.close()
    finally:
        srv.stop()
    # The edit changed the Ball's x and nothing else: every other line is the file's.
    before, after = first.splitlines(), moved.splitlines()
    assert len(before) == len(after)
    assert sum(a != b for a, b in zip(before, after, strict=True)) == 1
    assert not errors
