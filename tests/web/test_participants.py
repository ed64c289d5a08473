"""Whatever a participant does, nothing they did is lost, on SQLite and PostgreSQL: two tabs
placing in turn, a second device, a reload during a run, 30 s offline, a tab closed mid-run and
reopened, the server SIGKILLed and restarted mid-level, a slow network; then seeded random
mixtures of all of them. After each, every placement any page logged is in the store exactly
once (docs/experiments.md, "One page at a time")."""

from __future__ import annotations

import os
import random

import pytest
from participants import CHROMIUM, FLAGS, Tab, check_logs_against_store, config, new_context
from playwright.sync_api import Error as PlaywrightError
from serverproc import ServerProcess

pytestmark = [pytest.mark.browser, pytest.mark.slow]
# Seeded interleavings per store; each store plays its own seeds (SQLite 0..N-1, PostgreSQL
# N..2N-1), so the suite covers 2N distinct mixtures. A closing note ran 200 per store.
INTERLEAVINGS = int(os.environ.get("VTOOLS_INTERLEAVINGS", "20"))


@pytest.fixture
def server(db_url, tmp_path):
    srv = ServerProcess(db_url, config(tmp_path)).start()
    yield srv
    srv.stop()


@pytest.fixture(scope="module")
def browser():
    if CHROMIUM is None:
        pytest.skip("Debian's chromium is not installed (make setup installs it)")
    sync_api = pytest.importorskip("playwright.sync_api")
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        yield b
        b.close()


def test_two_tabs_placing_in_turn(server, browser):
    ctx = new_context(browser)
    log: list = []
    a = Tab(ctx, server.url, "TWO", log)
    a.place(0)
    b = Tab(ctx, server.url, "TWO", log)  # the second tab takes the session over ...
    a.place(1)  # ... and the first, told at once, takes no more input (or, racing, is stored)
    b.place(2)
    a.page.wait_for_selector("#blocked:not([hidden])", timeout=5000)
    assert a.blocked() and not b.blocked()
    a.take_over()  # the participant goes on in the first tab: the second one stops
    a.place(3)
    b.page.wait_for_selector("#blocked:not([hidden])", timeout=5000)
    assert b.place(4) is False
    a.place(5)
    for t in (a, b):
        t.drained()
        t.collect()
    check_logs_against_store(server.url, log, a.sid)
    assert sum(1 for s in log if s["type"] == "placement") >= 4
    ctx.close()


def test_a_second_device(server, browser):
    phone, laptop = new_context(browser), new_context(browser)  # no storage in common
    log: list = []
    a = Tab(laptop, server.url, "DEV", log)
    a.place(0)
    b = Tab(phone, server.url, "DEV", log)
    a.place(1)  # before the laptop hears of the phone: stored, and its acknowledgement tells it
    a.page.wait_for_selector("#blocked:not([hidden])", timeout=8000)
    b.place(2)
    for t in (a, b):
        t.drained()
        t.collect()
    check_logs_against_store(server.url, log, a.sid)
    laptop.close()
    phone.close()


def test_a_reload_during_a_run(server, browser):
    ctx = new_context(browser)
    log: list = []
    a = Tab(ctx, server.url, "REL", log, speed=1)
    # The placement's event is held on the way, and the page reloads while the tool falls.
    a.page.route("**/events", lambda route: route.abort())
    a.place(0)
    a.page.unroute("**/events")
    a.reload()
    a.place(1)
    a.drained()
    a.collect()
    check_logs_against_store(server.url, log, a.sid)
    assert len(log) == 2
    ctx.close()


def test_thirty_seconds_offline(server, browser):
    ctx = new_context(browser)
    log: list = []
    a = Tab(ctx, server.url, "OFF", log)
    ctx.set_offline(True)
    for k in range(3):
        a.place(k)
    a.page.wait_for_selector("#saving:not([hidden])")
    a.page.wait_for_timeout(30000)
    ctx.set_offline(False)
    a.drained()
    a.collect()
    check_logs_against_store(server.url, log, a.sid)
    assert len(log) == 3
    ctx.close()


def test_a_tab_closed_mid_run_and_opened_again(server, browser):
    ctx = new_context(browser)
    log: list = []
    a = Tab(ctx, server.url, "CLO", log, speed=1)
    a.page.route("**/events", lambda route: route.abort())  # nothing gets through before it closes
    a.place(0)
    a.place(1)
    a.close()
    b = Tab(ctx, server.url, "CLO", log)  # later, the participant opens the study again
    b.place(2)
    b.settled()  # the closed page's queue is adopted once it has been silent 4 s, then sent
    b.collect()
    check_logs_against_store(server.url, log, a.sid)
    assert len(log) == 3
    ctx.close()


def test_the_server_killed_and_restarted_mid_level(server, browser):
    ctx = new_context(browser)
    log: list = []
    a = Tab(ctx, server.url, "KIL", log)
    a.place(0)
    server.kill()
    a.place(1)
    a.place(2)
    server.start()
    a.place(3)
    a.drained()
    a.collect()
    check_logs_against_store(server.url, log, a.sid)
    assert len(log) == 4
    ctx.close()


def test_a_slow_network(server, browser):
    ctx = new_context(browser)
    log: list = []

    def slow(route):
        try:
            route.request.frame.page.wait_for_timeout(1500)
            route.continue_()
        except PlaywrightError:
            pass  # the page went away while its request was held (a heartbeat at the end)

    a = Tab(ctx, server.url, "SLO", log)
    ctx.route("**/api/**", slow)
    for k in range(4):
        a.place(k)
    a.drained(timeout=120000)
    a.collect()
    check_logs_against_store(server.url, log, a.sid)
    assert len(log) == 4
    ctx.unroute_all(behavior="ignoreErrors")
    ctx.close()


def test_random_mixtures_of_all_of_it(server, browser, db_url):
    """Seeded random interleavings: tabs and devices opened, placements, take-overs, reloads,
    closes, offline spells and slow answers, one participant each; then every page's log
    against the store."""
    first = INTERLEAVINGS if db_url.startswith("postgresql") else 0
    for seed in range(first, first + INTERLEAVINGS):
        interleave(server, browser, seed)


def interleave(server, browser, seed: int) -> None:
    rng = random.Random(seed)
    pid = f"MIX{seed}"
    log: list = []
    contexts = [new_context(browser)]
    tabs = [Tab(contexts[0], server.url, pid, log)]
    k = 0
    try:
        for _ in range(rng.randint(4, 9)):
            live = [t for t in tabs if not t.page.is_closed()]
            action = rng.choice(["place", "place", "place", "tab", "device", "take_over", "reload", "close", "offline"])
            if action == "tab" and len(live) < 3:
                tabs.append(Tab(rng.choice(contexts), server.url, pid, log))
            elif action == "device" and len(contexts) < 2:
                contexts.append(new_context(browser))
                tabs.append(Tab(contexts[-1], server.url, pid, log))
            elif action == "take_over" and live:
                rng.choice(live).take_over()
            elif action == "reload" and live:
                rng.choice(live).reload()
            elif action == "close" and len(live) > 1:
                rng.choice(live).close()
            elif action == "offline" and live:
                t = rng.choice(live)
                t.context.set_offline(True)
                t.place(k)
                k += 1
                t.page.wait_for_timeout(rng.randint(200, 1500))
                t.context.set_offline(False)
            elif live:
                rng.choice(live).place(k)
                k += 1
        # Whatever closed pages left behind is adopted by a page of their browser.
        for ctx in contexts:
            if not [t for t in tabs if t.context is ctx and not t.page.is_closed()]:
                tabs.append(Tab(ctx, server.url, pid, log))
        for t in tabs:
            if not t.page.is_closed():
                t.settled()
                t.collect()
        check_logs_against_store(server.url, log, tabs[0].sid)
    finally:
        for ctx in contexts:
            ctx.close()
