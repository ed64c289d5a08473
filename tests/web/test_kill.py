"""SIGKILL in the middle of sessions loses no acknowledged event, on SQLite and PostgreSQL:
clients post events to a real server, the server is killed, restarted, and the export holds
every event that had been acknowledged (and the clients carry on where they were)."""

from __future__ import annotations

import csv
import io
import threading
import time

import httpx
import pytest
import sqlalchemy as sa
from scripted import HttpTransport, Participant
from serverproc import ADMIN, ServerProcess

from virtualtools.web.db import normalise_url

pytestmark = pytest.mark.slow


def test_sigkill_mid_session_loses_no_acknowledged_event(db_url, quick_config):
    server = ServerProcess(db_url, quick_config).start()
    try:
        acked: dict[str, list[int]] = {}
        stop = threading.Event()

        def client(i):
            with httpx.Client(base_url=server.url, timeout=5) as c:
                p = Participant(HttpTransport(c), f"K{i}")
                acked[p.sid] = []
                p.send("consent", {"agree": True, "version": "1"})
                acked[p.sid].append(0)
                while not stop.is_set():
                    try:
                        ack = p.send("heartbeat", {"n": p.seq})
                    except (httpx.HTTPError, AssertionError):
                        return  # the server is gone: what was acknowledged must survive
                    acked[p.sid].append(ack["seq"])

        threads = [threading.Thread(target=client, args=(i,)) for i in range(4)]
        for th in threads:
            th.start()
        deadline = time.time() + 30
        while time.time() < deadline and (len(acked) < 4 or min(len(v) for v in acked.values()) < 5):
            time.sleep(0.05)
        server.kill()
        stop.set()
        for th in threads:
            th.join(10)
        assert len(acked) == 4 and min(len(v) for v in acked.values()) >= 5

        server = ServerProcess(db_url, quick_config).start()
        r = httpx.get(server.url + "/admin/events.csv", headers={"Authorization": f"Bearer {ADMIN}"})
        assert r.status_code == 200
        stored: dict[str, list[int]] = {}
        for row in csv.DictReader(io.StringIO(r.text)):
            stored.setdefault(row["session_id"], []).append(int(row["seq"]))
        for sid, seqs in acked.items():
            # Every acknowledged event is there; at most one more (committed, ack not received).
            assert stored[sid][: len(seqs)] == seqs == list(range(len(seqs)))
            assert len(stored[sid]) - len(seqs) in (0, 1)
        # A returning participant resumes at the server's next seq.
        with httpx.Client(base_url=server.url, timeout=5) as c:
            t = HttpTransport(c)
            again = Participant(t, "K0")
            assert again.seq == len(stored[again.sid])
            assert again.send("heartbeat")["seq"] == again.seq - 1
    finally:
        server.stop()


def test_sigkill_with_placements_awaiting_resimulation_loses_none(db_url, quick_config):
    """Placements are acknowledged before the server re-simulates them: killed with a backlog,
    the next server re-simulates what was left, by itself, and every acknowledged placement is
    there with the server's outcome."""
    server = ServerProcess(db_url, quick_config).start()
    auth = {"Authorization": f"Bearer {ADMIN}"}
    try:
        acked: dict[str, list[tuple[float, float]]] = {}
        stop = threading.Event()

        def client(i):
            with httpx.Client(base_url=server.url, timeout=5) as c:
                p = Participant(HttpTransport(c), f"KP{i}")
                p.send("consent", {"agree": True, "version": "1"})
                p.send("instructions_done")
                acked[p.sid] = []
                k = 0
                while not stop.is_set():
                    x, y = 150.0 + 10 * (k % 30), 350.0 + 5 * (k % 7)
                    try:
                        p.place("obj1", x, y, False)
                    except (httpx.HTTPError, AssertionError):
                        return
                    acked[p.sid].append((x, y))
                    k += 1

        threads = [threading.Thread(target=client, args=(i,)) for i in range(4)]
        for th in threads:
            th.start()
        deadline = time.time() + 30
        while time.time() < deadline and (len(acked) < 4 or min(len(v) for v in acked.values()) < 5):
            time.sleep(0.02)
        server.kill()
        stop.set()
        for th in threads:
            th.join(10)
        assert min(len(v) for v in acked.values()) >= 5
        engine = sa.create_engine(normalise_url(db_url))
        with engine.connect() as conn:
            left = conn.execute(sa.text("select count(*) from placements where server_legal is null")).scalar()
        engine.dispose()

        server = ServerProcess(db_url, quick_config).start()
        for _ in range(1200):
            status = httpx.get(server.url + "/admin/status", headers=auth).json()["resimulation"]
            if status["pending"] == 0:
                break
            time.sleep(0.05)
        # What the killed server left pending, the new one re-simulated by itself.
        assert status["pending"] == 0 and status["resimulated_by_this_process"] >= left
        rows = httpx.get(server.url + "/admin/placements.json", headers=auth, timeout=60).json()
        stored: dict[str, list[tuple[float, float]]] = {}
        for r in rows:
            assert r["server_success"] is not None and r["outcomes_match"] is True, r
            stored.setdefault(r["session_id"], []).append((r["PosX"], r["PosY"]))
        for sid, placed in acked.items():
            assert stored[sid][: len(placed)] == placed and len(stored[sid]) - len(placed) in (0, 1)
    finally:
        server.stop()
