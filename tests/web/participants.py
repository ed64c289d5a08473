"""Driving participants' pages in Chromium for the behaviour tests (test_participants.py): open
the study, place tools by mouse, and compare what every page logged with what the store holds."""

from __future__ import annotations

import csv
import io
import json
import shutil
from collections import Counter
from pathlib import Path

import httpx
from serverproc import ADMIN

from virtualtools import check_placement, load_level
from virtualtools.web.experiment import BUNDLED, SUITE

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
TOOL_INDEX = {"obj1": 0, "obj2": 1, "obj3": 2}
PLAYGROUND = load_level(BUNDLED / "Playground.json")
# Legal spots in the playground, where a placement is never refused by the game.
SPOTS = [
    (t, (x, y))
    for y in range(380, 560, 45)
    for x in range(80, 540, 60)
    for t in ("obj1", "obj2", "obj3")
    if check_placement(PLAYGROUND, t, (x, y)).legal
]


def config(tmp_path: Path) -> Path:
    """A study whose playground lasts (participants place tools there as long as the test likes)."""
    cfg = {
        "name": "behaviour",
        "levels": [str(SUITE / f"{n}.json") for n in ("Bridge_A", "CupCart")],
        "playground": {"min_seconds": 600, "min_placements": 1000},
        "practice": {"time_limit_s": 120},
        "time_limit_s": 120,
    }
    p = tmp_path / "behaviour.json"
    p.write_text(json.dumps(cfg))
    return p


def new_context(browser):
    """A browser profile of its own (a device): its own storage, cookies and cache."""
    return browser.new_context(viewport={"width": 1100, "height": 800})


class Tab:
    """One page of a participant's session (a tab, or a page in another browser context)."""

    def __init__(self, context, url: str, pid: str, log: list, speed: int = 8):
        self.context, self.url, self.pid, self.log = context, url, pid, log
        self.page = context.new_page()
        self.errors: list[str] = []
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.on("dialog", lambda d: d.accept())  # "leave the page?" while saving: yes, as a person would
        self.speed = speed
        self.blocked_seen = False
        self.open()
        self.sid = self.page.evaluate("vtApp.sid")

    def open(self) -> None:
        self.page.goto(
            f"{self.url}/?PROLIFIC_PID={self.pid}&STUDY_ID=BEH&SESSION_ID=S-{self.pid}&noredirect=1&speed={self.speed}"
        )
        self.page.wait_for_function("window.vtApp && vtApp.state && vtApp.page", timeout=30000)
        stage = self.page.evaluate("vtApp.state.stage")
        if stage == "consent":
            self.page.click("#agree")
            self.page.wait_for_selector("#continue")
            stage = "instructions"
        if stage == "instructions":
            self.page.click("#continue")
        self.page.wait_for_selector("#scene", timeout=30000)

    def blocked(self) -> bool:
        b = self.page.evaluate("!document.querySelector('#blocked').hidden")
        self.blocked_seen |= b
        return b

    def collect(self) -> None:
        """Keep what this page logged (call before it reloads or closes)."""
        if self.page.is_closed():
            return
        sent = self.page.evaluate("vtApp ? vtApp.sent : []")
        self.log.extend(s for s in sent if s["type"] in ("placement", "illegal_click"))
        self.page.evaluate("vtApp && (vtApp.sent = [])")

    def place(self, k: int) -> bool:
        """Place the k-th spot's tool, by mouse; False if the page is blocked (the click is then
        on the notice, and nothing is placed)."""
        if self.blocked():
            return False
        tool, (x, y) = SPOTS[k % len(SPOTS)]
        n = self.page.evaluate("vtApp.sent.length")
        try:
            self.page.mouse.click(*self.page.evaluate(f"vtApp.game.toolPoint({TOOL_INDEX[tool]})"))
            px, py = self.page.evaluate(f"vtApp.game.clientPoint({x}, {y})")
        except Exception:  # noqa: BLE001 - the game went away under the click: blocked meanwhile
            return not self.blocked() and False
        self.page.mouse.move(px, py)
        self.page.mouse.click(px, py)
        try:
            self.page.wait_for_function(
                f"vtApp.sent.length > {n} || !document.querySelector('#blocked').hidden", timeout=5000
            )
        except Exception:  # noqa: BLE001
            pass
        self.page.evaluate("vtApp.game && vtApp.game.reset && vtApp.game.reset()")  # ready for the next
        return self.page.evaluate(f"vtApp.sent.length > {n}")

    def take_over(self) -> None:
        if self.blocked():
            self.page.click("#takeover")
            self.page.wait_for_function("document.querySelector('#blocked').hidden", timeout=20000)
            self.page.wait_for_selector("#scene", timeout=20000)

    def reload(self) -> None:
        self.collect()
        self.page.reload()
        self.page.wait_for_function("window.vtApp && vtApp.state && vtApp.page", timeout=30000)
        self.page.wait_for_selector("#scene", timeout=30000)

    def close(self) -> None:
        self.collect()
        self.page.close()

    def drained(self, timeout: int = 60000) -> None:
        self.page.wait_for_function("vtApp.outbox.pending() === 0", timeout=timeout)

    def settled(self, timeout: int = 60000) -> None:
        """Nothing queued here, and nothing left in this browser by pages of the session that
        are gone (their queues adopted and sent: a closed page's, once it has been silent 4 s)."""
        left = """() => {
            const prefix = `vt-outbox-${vtApp.sid}-`;
            for (let i = 0; i < localStorage.length; i++) {
                const k = localStorage.key(i);
                if (k.startsWith(prefix) && JSON.parse(localStorage.getItem(k) || '[]').length) return false;
            }
            return vtApp.outbox.pending() === 0;
        }"""
        self.page.wait_for_function(left, timeout=timeout, polling=250)


def stored_events(url: str) -> list[dict]:
    auth = {"Authorization": f"Bearer {ADMIN}"}
    return list(csv.DictReader(io.StringIO(httpx.get(url + "/admin/events.csv", headers=auth, timeout=60).text)))


def check_logs_against_store(url: str, log: list, session: str) -> list[dict]:
    """Every placement a page logged is in the store (by page, type and payload), each exactly
    once, and the store holds no placement of ``session`` that no page logged. Returns the
    session's stored events."""
    events = [e for e in stored_events(url) if e["session_id"] == session]
    stored = Counter(
        (e["page"], e["type"], e["client_ms"], json.dumps(json.loads(e["payload"]), sort_keys=True))
        for e in events
        if e["type"] in ("placement", "illegal_click")
    )
    made = Counter(
        (s["page"], s["type"], str(s.get("client_ms", "")), json.dumps(s["payload"], sort_keys=True)) for s in log
    )
    # The page logs the payload; its level time is in the store only: compare without it.
    strip = lambda c: Counter({(k[0], k[1], k[3]): v for k, v in c.items()})  # noqa: E731
    missing = strip(made) - strip(stored)
    assert not missing, f"placements a page made that the store lacks: {list(missing)[:5]}"
    extra = strip(stored) - strip(made)
    assert not extra, f"placements stored that no page made (duplicates?): {list(extra)[:5]}"
    return events
