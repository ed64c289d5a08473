"""Make the level editor's screenshots in docs/img (editor-*.png): run
``python tests/web/make_editor_screenshots.py`` from the repository root (needs chromium)."""

from __future__ import annotations

import shutil
import sys
import tempfile
from pathlib import Path

from editorproc import EditorProcess, click_world, open_editor, settled, world_point
from participants import CHROMIUM, FLAGS
from playwright.sync_api import sync_playwright

from virtualtools.levels import SUITE_DIR

OUT = Path(__file__).resolve().parents[2] / "docs" / "img"


def main() -> None:
    """Open a bundled level in the editor and photograph each part of it at work."""
    OUT.mkdir(parents=True, exist_ok=True)
    # The editor runs in a scratch folder on a relative level folder, so the page shows the
    # folder as a user would type it, not this machine's temporary path.
    base = Path(tempfile.mkdtemp(prefix="editor-shots-"))
    folder = Path("my-study") / "levels"
    (base / folder).mkdir(parents=True)
    shutil.copyfile(SUITE_DIR / "Ledge.json", base / folder / "Ledge.json")
    srv = EditorProcess(folder, "Ledge.json", cwd=base).start()
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
            errors: list[str] = []
            page = open_editor(browser, srv.url, errors)
            page.wait_for_function("Editor.S.name === 'Ledge'")
            settled(page)
            click_world(page, 160, 315)  # the ball: selected, its fields and handles shown
            page.screenshot(path=OUT / "editor-overview.png")
            page.keyboard.press("p")
            for x, y in [(380, 450), (480, 450), (480, 540), (430, 470)]:
                click_world(page, x, y)
            page.mouse.move(*world_point(page, 430, 470))
            page.screenshot(path=OUT / "editor-drawing.png")
            page.keyboard.press("Escape")
            page.keyboard.press("v")
            page.evaluate("Editor.select('Table')")
            page.fill("#f-vertices", "0, 0\n200, 0\n200, 300\n0, 300")
            page.press("#f-vertices", "Tab")
            settled(page)
            page.screenshot(path=OUT / "editor-validator.png")
            page.click("#verdict-fix")
            settled(page)
            page.click("#try")
            page.click("#try-obj1")
            page.mouse.move(*world_point(page, 120, 330))
            page.screenshot(path=OUT / "editor-try.png")
            page.click("#try")
            page.click("#run-check")
            page.wait_for_function(
                "document.querySelector('#check-result').textContent.includes('guessing rate')", timeout=600000
            )
            page.select_option("#ssup-runs", "3")
            page.click("#run-ssup")
            page.wait_for_function(
                "document.querySelector('#ssup-result').textContent.startsWith('SSUP solved')", timeout=600000
            )
            page.locator("#side").evaluate("el => el.scrollTo(0, el.scrollHeight)")
            page.screenshot(path=OUT / "editor-check.png")
            if errors:
                sys.exit(f"page errors: {errors}")
            browser.close()
    finally:
        srv.stop()
        shutil.rmtree(base, ignore_errors=True)


if __name__ == "__main__":
    main()
