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
from scripted import HttpTransport, Participant
from serverproc import ADMIN, ServerProcess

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
