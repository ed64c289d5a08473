"""A scripted participant that follows the page's protocol (sequence numbers, one event at a
time), over any transport: the store itself, FastAPI's TestClient, or HTTP to a server."""

from __future__ import annotations

import time

from virtualtools.web.errors import WebError

# Known solutions of the bundled practice levels (found with the engine when they were made).
PRACTICE_SOLUTIONS = {"Practice_1": ("obj1", 360.0, 190.0), "Practice_2": ("obj1", 240.0, 400.0)}


class FakeClock:
    """A server clock the test moves on by hand (``Store(..., clock=FakeClock())``)."""

    def __init__(self, t: float = 1.9e9):
        self.t = t

    def __call__(self) -> float:
        return self.t

    def advance(self, seconds: float) -> None:
        self.t += seconds


class StoreTransport:
    """Calls the store directly; refusals come back as (status, body) like HTTP's."""

    def __init__(self, store):
        self.store = store

    def wait(self, seconds):
        """Let ``seconds`` pass on the server's clock."""
        if isinstance(self.store.clock, FakeClock):
            self.store.clock.advance(seconds)
        else:
            time.sleep(seconds)

    def start(self, pid, study="S1", session="X1"):
        return self._call(self.store.start, {"PROLIFIC_PID": pid, "STUDY_ID": study, "SESSION_ID": session})

    def _call(self, f, *a):
        try:
            return 200, f(*a)
        except WebError as e:
            return e.status, {"detail": str(e), **e.extra}

    def event(self, sid, token, ev):
        return self._call(self.store.append, sid, token, ev)

    def state(self, sid, token):
        return self._call(self.store.state, sid, token)

    def complete(self, sid, token, next_seq):
        return self._call(self.store.complete, sid, token, next_seq)

    def complete_page(self, sid, token, next_seq, page, events, placements):
        return self._call(
            lambda: self.store.complete(sid, token, next_seq, page=page, events=events, placements=placements)
        )


class HttpTransport:
    """Over an httpx-like client (TestClient or httpx.Client with a base URL)."""

    def __init__(self, client):
        self.c = client

    def wait(self, seconds):
        time.sleep(seconds)

    def _json(self, r):
        try:
            return r.status_code, r.json()
        except ValueError:
            return r.status_code, {"detail": r.text}

    def start(self, pid, study="S1", session="X1"):
        return self._json(
            self.c.post("/api/session", json={"PROLIFIC_PID": pid, "STUDY_ID": study, "SESSION_ID": session})
        )

    def event(self, sid, token, ev):
        return self._json(self.c.post(f"/api/session/{sid}/events", json=ev, headers={"X-Session-Token": token}))

    def state(self, sid, token):
        return self._json(self.c.get(f"/api/session/{sid}/state", headers={"X-Session-Token": token}))

    def complete(self, sid, token, next_seq):
        return self._json(
            self.c.post(f"/api/session/{sid}/complete", json={"next_seq": next_seq}, headers={"X-Session-Token": token})
        )


class Participant:
    """One participant's session; ``send`` numbers events and asserts they are stored."""

    def __init__(self, transport, pid, study="S1"):
        self.t = transport
        status, body = transport.start(pid, study)
        assert status == 200, body
        self.sid, self.token = body["session_id"], body["token"]
        self.seq = body["state"]["next_seq"]
        self.acks: list[dict] = []

    def send(self, type_, payload=None, client_ms=None):
        ev = {"seq": self.seq, "type": type_, "payload": payload or {}, "client_ms": client_ms}
        status, ack = self.t.event(self.sid, self.token, ev)
        assert status == 200, (ev, status, ack)
        self.seq += 1
        self.acks.append(ack)
        return ack

    def state(self):
        status, body = self.t.state(self.sid, self.token)
        assert status == 200, body
        return body

    def place(self, tool, x, y, success, ms=1000, legal=True):
        st = self.state()
        kind = "placement" if legal else "illegal_click"
        p = {"level": st["level"], "tool": tool, "x": x, "y": y, "legal": legal, "success": success if legal else None}
        return self.send(kind, p, ms)

    def advance(self):
        return self.send("advance", {"level": self.state()["level"]})

    def through_practice(self, pg_wait: float):
        """Consent, instructions, the playground (two placements, a wait), two practice levels."""
        self.send("consent", {"agree": True, "version": "1"})
        self.send("instructions_done")
        self.place("obj1", 300.0, 400.0, False, 500)
        self.place("obj2", 100.0, 450.0, False, 900)
        self.t.wait(pg_wait)
        assert self.advance()["accepted"]
        for name in ("Practice_1", "Practice_2"):
            assert self.state()["level"] == name
            tool, x, y = PRACTICE_SOLUTIONS[name]
            assert self.place(tool, x, y, True)["server_outcome"] == "pending"
            # Accepted before the time limit only if the server's re-simulation solved it.
            assert self.advance()["accepted"]
