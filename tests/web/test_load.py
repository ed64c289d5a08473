"""100 scripted participants (HTTP clients following the page's protocol) go through the whole
procedure at once on a real server, while 3 real Chromium participants play at the same time;
every action of every one of them is stored, in order, and every session ends with its code."""

from __future__ import annotations

import csv
import io
import threading
from collections import Counter

import httpx
import pytest
from scripted import HttpTransport, Participant
from serverproc import ADMIN, ServerProcess
from test_e2e import CHROMIUM, FLAGS, PRACTICE, Player

from virtualtools import load_level
from virtualtools.web.experiment import SUITE

pytestmark = [pytest.mark.slow, pytest.mark.browser]


def solution(name):
    s = load_level(SUITE / f"{name}.json").extra["meta"]["solutions"][0]
    return s["tool"], round(s["position"][0]), round(s["position"][1])


def scripted(url, i, results, errors):
    try:
        with httpx.Client(base_url=url, timeout=60) as c:
            p = Participant(HttpTransport(c), f"L{i}", study="LOAD")
            p.through_practice(0.35)
            for _ in range(3):
                tool, x, y = solution(p.state()["level"])
                assert p.place(tool, float(x), float(y), True)["accepted"]
                assert p.advance()["accepted"]  # the export below checks the server's outcomes
            p.send("debrief_done")
            status, done = p.t.complete(p.sid, p.token, p.seq)
            assert status == 200, done
            results[p.sid] = (p.seq, done["code"])
    except Exception as e:  # noqa: BLE001 - reported by the test
        errors.append(f"L{i}: {e!r}")


def test_100_scripted_and_3_browser_participants_lose_nothing(quick_config, tmp_path):
    if CHROMIUM is None:
        pytest.skip("Debian's chromium is not installed (make setup installs it)")
    sync_api = pytest.importorskip("playwright.sync_api")
    server = ServerProcess(str(tmp_path / "load.db"), quick_config).start()
    try:
        results, errors = {}, []
        threads = [threading.Thread(target=scripted, args=(server.url, i, results, errors)) for i in range(100)]
        for th in threads:
            th.start()
        with sync_api.sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
            players = []
            for k in range(3):
                page = browser.new_context(viewport={"width": 1000, "height": 760}).new_page()
                page.goto(server.url + f"/?PROLIFIC_PID=B{k}&STUDY_ID=LOAD&SESSION_ID=b&noredirect=1&speed=20")
                # 100 clients and 3 browsers share 2 cores: the server answers slowly, not wrongly.
                players.append(Player(page, tmp_path, timeout_ms=120_000))
            # Round-robin, one step of each browser participant at a time (Playwright's sync API
            # is single-threaded).
            for sel in ("#agree", "#continue"):
                for me in players:
                    me.page.wait_for_selector(sel, timeout=120_000)
                    me.page.click(sel)
            for me in players:
                me.page.wait_for_selector("#scene", timeout=120_000)
                me.place("obj1", 300, 400)
                me.page.click("#reset")
                me.place("obj2", 100, 450)
            for _ in range(5):  # two practice levels, three main levels
                for me in players:
                    me.next()
                for me in players:
                    name = me.level()
                    me.place(*(PRACTICE[name] if name in PRACTICE else solution(name)))
            for me in players:
                me.next()
                me.page.wait_for_selector("#finish", timeout=120_000)
                me.page.click("#finish")
            for me in players:
                me.page.wait_for_selector("#code", timeout=120_000)
                assert me.page.inner_text("#code") == "C1COMPLETE"
            # What each page sent and had acknowledged. How many events a page sends varies under
            # load (a page clicked on before its success animation ends sends no success_seen),
            # so the test compares the store with the page itself, not with a count.
            pages = {
                me.page.evaluate("vtApp.sid"): me.page.evaluate(
                    "({types: vtApp.sent.map((e) => e.type), acks: vtApp.outbox.acks.map((a) => a.seq),"
                    " pending: vtApp.outbox.pending(), next: vtApp.outbox.nextSeq})"
                )
                for me in players
            }
            browser.close()
        for th in threads:
            th.join(120)
        assert not errors, errors[:3]
        assert len(results) == 100 and {code for _, code in results.values()} == {"C1COMPLETE"}

        auth = {"Authorization": f"Bearer {ADMIN}"}
        events = list(csv.DictReader(io.StringIO(httpx.get(server.url + "/admin/events.csv", headers=auth).text)))
        by, types = {}, {}
        for e in events:
            by.setdefault(e["session_id"], []).append(int(e["seq"]))
            types.setdefault(e["session_id"], []).append(e["type"])
        assert len(by) == 103
        assert all(seqs == list(range(len(seqs))) for seqs in by.values())
        for sid, (n, _) in results.items():
            assert len(by[sid]) == n
        # The browsers' events: every event each page sent is stored, in the page's order, and
        # nothing was left unsent; what the page saw acknowledged is among them.
        for sid, page in pages.items():
            assert page["pending"] == 0, (sid, page)
            n = page["next"]
            assert by[sid][:n] == list(range(n)) and types[sid][:n] == page["types"], (sid, page, types[sid])
            # After the page was read, only the attention events a page sends by itself (closing
            # it blurs and hides it; a heartbeat may fall due) may follow.
            assert set(types[sid][n:]) <= {"visibility", "focus", "blur", "heartbeat"}, (sid, types[sid][n:])
            assert set(page["acks"]) <= set(by[sid]), (sid, page)
            # The whole procedure: the playground's two placements, then five levels solved.
            counts = Counter(page["types"])
            assert counts["placement"] >= 7 and counts["advance"] >= 6, (sid, counts)
        rows = list(csv.DictReader(io.StringIO(httpx.get(server.url + "/admin/export.csv", headers=auth).text)))
        assert len(rows) == 103 * 3 and all(r["outcomes_match"] == "True" and r["SuccessPlace"] == "True" for r in rows)
        assert Counter(r["ID"] for r in rows).most_common(1)[0][1] == 3
    finally:
        server.stop()
