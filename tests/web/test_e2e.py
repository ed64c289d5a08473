"""End to end: a scripted participant in Debian's chromium (Playwright) goes through consent,
instructions, the playground, both practice levels and three main levels, clicking at known
world positions (a success, a failure, an illegal click refused), resets, reloads mid-level and
resumes, finishes and sees the completion code. Then the export is checked against what it did,
and the server's simulated outcome against the page's, for every placement.

Screenshots go to a temporary folder, or to $VTOOLS_SCREENSHOTS (docs/screenshots) if set."""

from __future__ import annotations

import csv
import io
import json
import os
import shutil
from pathlib import Path

import httpx
import pytest
import sqlalchemy as sa
from serverproc import ADMIN, ServerProcess

from virtualtools import check_placement, load_level, simulate
from virtualtools.web.experiment import SUITE

pytestmark = [pytest.mark.browser, pytest.mark.slow]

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
PRACTICE = {"Practice_1": ("obj1", 360, 190), "Practice_2": ("obj1", 240, 400)}
TOOL_INDEX = {"obj1": 0, "obj2": 1, "obj3": 2}


@pytest.fixture
def server(tmp_path):
    cfg = {
        "name": "e2e",
        "levels": [str(SUITE / f"{n}.json") for n in ("Bridge_A", "Bridge_B", "CupCart", "Ledge", "Ledge_B")],
        "playground": {"min_seconds": 1, "min_placements": 2},
        "practice": {"time_limit_s": 120},
        "time_limit_s": 4,
    }
    (tmp_path / "e2e.json").write_text(json.dumps(cfg))
    srv = ServerProcess(str(tmp_path / "e2e.db"), tmp_path / "e2e.json").start()
    yield srv
    srv.stop()


@pytest.fixture
def browser():
    if CHROMIUM is None:
        pytest.skip("Debian's chromium is not installed (make setup installs it)")
    sync_api = pytest.importorskip("playwright.sync_api")
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        yield b
        b.close()


class Player:
    """Drives the page like a person: clicks on tool boxes and world positions."""

    def __init__(self, page, shots: Path, timeout_ms: int = 20000):
        self.page = page
        self.shots = shots
        self.timeout = timeout_ms  # for waits on the server (longer under the load test)
        self.done: list[tuple] = []  # (level, tool, x, y, legal, page's success)

    def shot(self, name):
        self.page.screenshot(path=str(self.shots / f"{name}.png"))

    def level(self):
        return self.page.evaluate("vtApp.state.level")

    def click_world(self, tool, x, y):
        self.page.mouse.click(*self.page.evaluate(f"vtApp.game.toolPoint({TOOL_INDEX[tool]})"))
        px, py = self.page.evaluate(f"vtApp.game.clientPoint({x}, {y})")
        self.page.mouse.move(px, py)
        self.page.mouse.click(px, py)

    def place(self, tool, x, y):
        """Click tool then (x, y); returns the event the page sent (placement or illegal_click)."""
        n = self.page.evaluate("vtApp.sent.length")
        self.click_world(tool, x, y)
        find = f"vtApp.sent.slice({n}).find((e) => e.type === 'placement' || e.type === 'illegal_click')"
        self.page.wait_for_function(f"!!{find}", timeout=self.timeout)
        ev = self.page.evaluate(find)
        p = ev["payload"]
        assert (p["tool"], p["x"], p["y"]) == (tool, x, y), ev
        self.done.append((self.level(), tool, x, y, ev["type"] == "placement", p["success"]))
        return ev

    def wait_saved(self):
        self.page.wait_for_function("vtApp.outbox.pending() === 0", timeout=self.timeout)

    def next(self):
        self.page.wait_for_selector("#next:not([disabled])", timeout=self.timeout)
        stage_index = self.page.evaluate("vtApp.state.stage_index")
        self.page.click("#next")
        self.page.wait_for_function(f"vtApp.state.stage_index > {stage_index}", timeout=self.timeout)


def to_playground(page, url, pid, speed):
    """Open the study as participant ``pid`` and go through consent and instructions."""
    page.goto(url + f"/?PROLIFIC_PID={pid}&STUDY_ID=STUDY&SESSION_ID=S-{pid}&noredirect=1&speed={speed}")
    page.wait_for_selector("#agree")
    page.click("#agree")
    page.wait_for_selector("#continue")
    page.click("#continue")
    page.wait_for_selector("#scene")


def illegal_spot(level):
    """The illegal position (overlapping an object) nearest the middle of the scene."""
    spots = sorted(
        ((x, y) for x in range(20, 600, 20) for y in range(20, 600, 20)),
        key=lambda p: (p[0] - 300) ** 2 + (p[1] - 300) ** 2,
    )
    return next(p for p in spots if not check_placement(level, "obj1", p).legal)


def test_a_participant_plays_through_and_the_export_matches(server, browser, tmp_path):
    shots = Path(os.environ.get("VTOOLS_SCREENSHOTS") or tmp_path)
    shots.mkdir(parents=True, exist_ok=True)
    page = browser.new_page(viewport={"width": 1100, "height": 800})
    errors = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(server.url + "/?PROLIFIC_PID=E2E1&STUDY_ID=STUDY&SESSION_ID=S1&noredirect=1&speed=8")
    me = Player(page, shots)

    page.wait_for_selector("#agree")
    me.shot("1-consent")
    page.click("#agree")
    page.wait_for_selector("#continue")
    me.shot("2-instructions")
    page.click("#continue")

    # The playground: two placements, at least a second.
    page.wait_for_selector("#scene")
    assert me.level() == "Playground"
    me.place("obj1", 300, 400)
    page.wait_for_timeout(600)
    me.shot("3-playground")
    page.click("#reset")
    me.place("obj2", 100, 450)
    me.next()

    for name in ("Practice_1", "Practice_2"):
        assert me.level() == name
        ev = me.place(*PRACTICE[name])
        assert ev["payload"]["success"] is True
        page.wait_for_selector(".note.success", timeout=20000)
        if name == "Practice_1":
            me.shot("4-practice-solved")
        me.next()

    # Three main levels: an illegal click refused, a failure, reset, a reload, a success;
    # a success; a failure and moving on once the time limit has passed.
    seen = []
    for i in range(3):
        name = me.level()
        seen.append(name)
        level = load_level(SUITE / f"{name}.json")
        meta = level.extra["meta"]
        good, bad = meta["solutions"][0], meta["failures"][0]
        if i == 0:
            me.shot("5-level")
            x, y = illegal_spot(level)
            page.mouse.click(*page.evaluate("vtApp.game.toolPoint(0)"))
            page.mouse.move(*page.evaluate(f"vtApp.game.clientPoint({x}, {y})"))
            me.shot("6-ghost-illegal")
            ev = me.place("obj1", x, y)
            assert ev["type"] == "illegal_click" and page.evaluate("vtApp.game.run") is None
            assert "can't place" in page.inner_text("#note")
        if i in (0, 2):
            ev = me.place(bad["tool"], *[round(v) for v in bad["position"]])
            assert ev["type"] == "placement" and ev["payload"]["success"] is False
            page.wait_for_timeout(800)
            page.click("#reset")
        if i == 0:
            me.wait_saved()
            before = page.evaluate("vtApp.state.elapsed_ms + (performance.now() - vtApp.t0)")
            page.reload()
            page.wait_for_selector("#scene")
            assert me.level() == name
            # The clock kept running through the reload.
            assert page.evaluate("vtApp.state.elapsed_ms") >= before
            assert page.evaluate("vtApp.state.attempts") == 1
        if i in (0, 1):
            ev = me.place(good["tool"], *[round(v) for v in good["position"]])
            assert ev["payload"]["success"] is True
            page.wait_for_selector(".note.success", timeout=30000)
            if i == 0:
                me.shot("7-success")
        if i == 2:  # unsolved: once the time limit has passed the page says they may move on (S1)
            page.wait_for_selector(".note.moveon-ok", timeout=30000)
            assert "you may move on" in page.inner_text("#note")
        me.next()

    page.wait_for_selector("#finish")
    me.shot("8-debrief")
    page.click("#finish")
    page.wait_for_selector("#code")
    me.shot("9-completion-code")
    assert page.inner_text("#code") == "C1COMPLETE"
    assert not errors, errors

    auth = {"Authorization": f"Bearer {ADMIN}"}
    rows = list(csv.DictReader(io.StringIO(httpx.get(server.url + "/admin/export.csv", headers=auth).text)))
    mine = [d for d in me.done if d[0] in seen and d[4]]
    assert [(r["Trial"], r["Tool"], float(r["PosX"]), float(r["PosY"])) for r in rows] == [
        (d[0], d[1], d[2], d[3]) for d in mine
    ]
    assert [int(r["AttemptNum"]) for r in rows] == [0, 1, 0, 0]
    assert [r["SuccessTrial"] for r in rows] == ["True", "True", "True", "False"]
    for r, d in zip(rows, mine):
        assert r["ID"] == "Subj_1" and r["stage"] == "main"
        assert r["client_success"] == str(d[5]) == r["server_success"] == r["SuccessPlace"]
        assert r["outcomes_match"] == "True"
        want = simulate(
            load_level(SUITE / f"{r['Trial']}.json"), r["Tool"], (float(r["PosX"]), float(r["PosY"]))
        ).success
        assert r["server_success"] == str(want)
    # Every placement the page made, practice and illegal clicks included: server == page.
    events = list(csv.DictReader(io.StringIO(httpx.get(server.url + "/admin/events.csv", headers=auth).text)))
    acks = [json.loads(e["ack"]) for e in events if e["type"] in ("placement", "illegal_click")]
    assert len(acks) == len(me.done) and all(a["server_outcome"] == "pending" for a in acks)
    # The export has settled every re-simulation; the placements table holds them all.
    engine = sa.create_engine(f"sqlite:///{server.db_url}")
    with engine.connect() as conn:
        sims = conn.execute(sa.text("select client_legal, server_legal, match from placements order by id")).all()
    engine.dispose()
    assert [bool(r.client_legal) for r in sims] == [d[4] for d in me.done]
    assert all(r.match for r in sims) and all(r.server_legal is not None for r in sims)
    assert [e["seq"] for e in events] == [str(i) for i in range(len(events))]
    assert {"reset", "success_seen", "context", "advance"} <= {e["type"] for e in events}


def test_the_outbox_keeps_events_through_a_lost_connection_and_a_reload(server, browser):
    page = browser.new_page(viewport={"width": 1100, "height": 800})
    to_playground(page, server.url, "E2E2", 8)
    me = Player(page, Path("."))
    # The connection drops: events wait in the outbox, "saving…" shows, moving on is blocked.
    page.route("**/events", lambda route: route.abort())
    me.place("obj1", 300, 400)
    page.click("#reset")
    me.place("obj2", 100, 450)
    page.wait_for_selector("#saving:not([hidden])")
    assert page.evaluate("vtApp.outbox.pending()") >= 2
    stored = json.loads(page.evaluate("localStorage.getItem('vt-outbox-' + vtApp.sid + '-' + vtApp.page)"))
    assert [e["type"] for e in stored if e["type"] in ("placement", "reset")] == ["placement", "reset", "placement"]
    page.wait_for_timeout(1100)
    assert page.is_disabled("#next")
    # A reload while offline: the page resends what was not acknowledged, in order.
    page.unroute("**/events")
    page.reload()
    page.wait_for_selector("#scene")
    page.wait_for_function("vtApp.outbox.pending() === 0", timeout=20000)
    assert page.is_hidden("#saving")
    me.next()
    assert me.level() == "Practice_1"
    auth = {"Authorization": f"Bearer {ADMIN}"}
    events = list(csv.DictReader(io.StringIO(httpx.get(server.url + "/admin/events.csv", headers=auth).text)))
    mine = [e for e in events if e["pseudonym"] == "Subj_1"]
    assert [e["seq"] for e in mine] == [str(i) for i in range(len(mine))]
    placed = [json.loads(e["payload"]) for e in mine if e["type"] == "placement"]
    assert [(p["tool"], p["x"], p["y"]) for p in placed] == [("obj1", 300, 400), ("obj2", 100, 450)]


def test_moving_on_while_a_run_plays_sends_nothing_for_the_level_left(server, browser):
    """A participant clicks Next while the run is still playing and the server is slow to answer:
    the old run must not go on to report a success for the level the server has already left
    (the server would refuse it, and the page's log and the store would disagree)."""
    page = browser.new_page(viewport={"width": 1100, "height": 800})
    to_playground(page, server.url, "E2E4", 1)
    me = Player(page, Path("."))
    me.place("obj1", 300, 400)
    page.click("#reset")
    me.place("obj2", 100, 450)
    me.next()
    assert me.level() == "Practice_1"
    # The advance cannot get through for 6 s (the outbox retries); at the world's own speed
    # the run goes on past its 3 s on the goal meanwhile, unless the page stopped it.
    held = {"on": True}

    def slow(route):
        if held["on"] and '"advance"' in (route.request.post_data or ""):
            route.abort()
        else:
            route.continue_()

    page.route("**/events", slow)
    me.place(*PRACTICE["Practice_1"])
    page.wait_for_selector("#next:not([disabled])")
    page.click("#next")
    page.wait_for_timeout(6000)
    held["on"] = False
    page.wait_for_function("vtApp.state.level === 'Practice_2'", timeout=20000)
    page.wait_for_function("vtApp.outbox.pending() === 0", timeout=20000)
    sent = page.evaluate("vtApp.sent.map((e) => [e.type, (e.payload && e.payload.level) || null])")
    left = sent.index(["advance", "Practice_1"])
    assert ["success_seen", "Practice_1"] not in sent[left:], sent
    auth = {"Authorization": f"Bearer {ADMIN}"}
    events = list(csv.DictReader(io.StringIO(httpx.get(server.url + "/admin/events.csv", headers=auth).text)))
    mine = [e["type"] for e in events if e["pseudonym"] == "Subj_1"]
    assert mine[: len(sent)] == [t for t, _ in sent]


def test_the_replay_viewer_plays_a_placement_with_the_same_outcome(server, browser, tmp_path):
    page = browser.new_page(viewport={"width": 1100, "height": 800})
    page.goto(server.url + "/replay?level=CupCart&tool=obj3&x=170&y=530&speed=20")
    page.wait_for_selector("#outcome.success", timeout=20000)
    assert page.evaluate("vtReplay.outcome") is True
    # A published-format file: a failure plays as one.
    f = tmp_path / "p.csv"
    f.write_text(
        "ID,Trial,AttemptNum,Tool,PosX,PosY,Time,SuccessTrial,TrialOrder,SuccessPlace\nM1,CupCart,0,obj1,390.0,270.0,1,False,0,False\n"
    )
    page.set_input_files("#file", str(f))
    page.wait_for_selector("#list option")
    page.select_option("#list", "0")
    page.wait_for_function("vtReplay.outcome === false")
    assert page.evaluate("vtReplay.game.placed") == {"tool": "obj1", "x": 390, "y": 270}


def test_withdrawing_from_any_page_ends_with_the_withdrawal_code(server, browser):
    page = browser.new_page(viewport={"width": 1100, "height": 800})
    page.goto(server.url + "/?PROLIFIC_PID=E2E3&STUDY_ID=STUDY&SESSION_ID=S3&noredirect=1")
    page.wait_for_selector("#agree")
    page.click("#agree")
    page.wait_for_selector("#continue")
    page.on("dialog", lambda d: d.accept())
    page.click("#withdraw")
    page.wait_for_selector("#code")
    assert page.inner_text("#code") == "C2WITHDRAWN"
    assert "prolific" in page.get_attribute("#redirect", "href")


def test_world_positions_are_exact_at_another_pixel_ratio_and_window_size(server, browser):
    ctx = browser.new_context(viewport={"width": 760, "height": 560}, device_scale_factor=2)
    page = ctx.new_page()
    to_playground(page, server.url, "E2E4", 20)
    # The backing store is in device pixels: twice the CSS width, rounded once (not twice the
    # rounded CSS width: 493.625 CSS px is 987 device px).
    css_width = page.evaluate("vtApp.game.canvas.getBoundingClientRect().width")
    assert abs(page.evaluate("vtApp.game.canvas.width") - 2 * css_width) <= 0.5
    me = Player(page, Path("."))
    for tool, x, y in (("obj1", 301, 399), ("obj3", 77, 523), ("obj2", 555, 321)):
        assert me.place(tool, x, y)["payload"]["x"] == x
        page.click("#reset")
    assert page.is_hidden("#toosmall")
    page.set_viewport_size({"width": 500, "height": 400})
    page.wait_for_selector("#toosmall", state="visible")
    ctx.close()
