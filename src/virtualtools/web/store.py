"""The experiment store: sessions, the append-only event log and what is derived from it.

An event is acknowledged only after the transaction that appends it (and updates the derived
tables and the session's flow) has committed. The same event sent again (same session, seq and
content) gets its original acknowledgement back; a seq beyond the next expected one is a gap
(409, with the expected number); a different event at a used seq is refused (409).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import random
import secrets
import threading
import time
from collections.abc import Callable
from typing import Any

import sqlalchemy as sa
from sqlalchemy.orm import Session as DB
from sqlalchemy.orm import sessionmaker

from .. import check_placement, simulate
from . import flow
from .db import open_engine
from .errors import Conflict, Forbidden, NotFound
from .experiment import Experiment
from .models import Audit, Event, Participant, Placement, Session, Setting
from .schemas import PAYLOADS, EventIn, StartRequest, parse


def digest(type_: str, client_ms: int | None, payload: dict[str, Any]) -> str:
    """What makes two events the same event."""
    body = json.dumps([type_, client_ms, payload], sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(body.encode()).hexdigest()


def session_token(secret: str, session_id: str) -> str:
    """The token a session's requests carry: only its own participant's page knows it."""
    return hashlib.sha256(f"{secret}:{session_id}".encode()).hexdigest()[:32]


class Store:
    """One experiment's data in one database (``url``: a file path, sqlite:// or postgresql://)."""

    def __init__(
        self,
        url: str,
        experiment: Experiment,
        *,
        secret: str | None = None,
        seed: int | None = None,
        clock: Callable[[], float] = time.time,
    ):
        # clock: the server's time (seconds); tests pass their own to step through time limits.
        self.clock = clock
        self.url = url
        self.experiment = experiment
        self.engine = open_engine(url)
        self.Session = sessionmaker(self.engine, expire_on_commit=False)
        # SQLite has one writer at a time; threads that queue here wake at once, where SQLite's
        # own busy handler would have them sleep and poll (up to 100 ms a time).
        self._lock = threading.Lock() if self.engine.dialect.name == "sqlite" else contextlib.nullcontext()
        self.secret = secret or self._secret()
        self._rng = random.Random(seed)

    def _secret(self) -> str:
        # Kept in the database: a restarted server still accepts the sessions it started.
        with self.tx() as db:
            row = db.get(Setting, "session_secret")
            if row is None:
                row = Setting(key="session_secret", value=secrets.token_hex(16))
                db.add(row)
            return row.value

    def close(self) -> None:
        self.engine.dispose()

    @contextlib.contextmanager
    def tx(self):
        with self._lock, self.Session.begin() as db:
            yield db

    # -- sessions -----------------------------------------------------------------------------

    def start(self, data: dict[str, Any]) -> dict[str, Any]:
        """Start or resume the session of (STUDY_ID, PROLIFIC_PID); returns its id, token and state."""
        req = parse(StartRequest, data)
        for attempt in range(3):
            try:
                with self.tx() as db:
                    s = self._find(db, req.STUDY_ID, req.PROLIFIC_PID)
                    resumed = s is not None
                    if s is None:
                        s = self._create(db, req)
                    elif self.experiment.config["resume"] == "refuse" and s.status == "active":
                        raise Conflict("this study does not allow resuming a session; please return it on Prolific")
                    out = {"session_id": s.id, "token": session_token(self.secret, s.id), "resumed": resumed}
                    out["state"] = flow.state(self.experiment, db, s, self.clock())
                    return out
            except sa.exc.IntegrityError:
                # Two first requests of the same participant at once: the other one created it.
                if attempt == 2:
                    raise
        raise AssertionError("unreachable")

    def _find(self, db: DB, study: str, pid: str) -> Session | None:
        q = sa.select(Session).join(Participant).where(Participant.study_id == study, Participant.prolific_pid == pid)
        return db.scalar(q)

    def _create(self, db: DB, req: StartRequest) -> Session:
        now = self.clock()
        p = Participant(
            study_id=req.STUDY_ID, prolific_pid=req.PROLIFIC_PID, pseudonym=secrets.token_hex(8), created_at=now
        )
        db.add(p)
        db.flush()
        p.pseudonym = f"Subj_{p.id}"
        plan = self.experiment.plan(random.Random(self._rng.getrandbits(64)))
        s = Session(
            id=secrets.token_hex(12),
            participant_id=p.id,
            prolific_session_id=req.SESSION_ID,
            experiment=self.experiment.name,
            created_at=now,
            status="active",
            plan=json.dumps(plan),
            stage_index=0,
            stage_started_at=now,
            next_seq=0,
        )
        db.add(s)
        db.flush()
        flow.create_assignments(self.experiment, db, s, plan)
        return s

    def session(self, db: DB, session_id: str, token: str | None, *, lock: bool = False) -> Session:
        s = db.get(Session, session_id, with_for_update=lock)
        if s is None:
            raise NotFound(f"no session {session_id!r}")
        if token is None or not secrets.compare_digest(token, session_token(self.secret, session_id)):
            raise Forbidden(f"the session token does not belong to session {session_id!r}")
        return s

    def state(self, session_id: str, token: str | None) -> dict[str, Any]:
        """Where the session is: stage, level, seconds on it, attempts, next seq, status."""
        with self.tx() as db:
            return flow.state(self.experiment, db, self.session(db, session_id, token), self.clock())

    # -- events -------------------------------------------------------------------------------

    def append(self, session_id: str, token: str | None, data: Any) -> dict[str, Any]:
        """Validate, apply and store one event; return its acknowledgement (after the commit)."""
        ev = parse(EventIn, data)
        payload = parse(PAYLOADS[ev.type], ev.payload, "payload.") if ev.type in PAYLOADS else None
        if payload is not None and hasattr(payload, "level") and payload.level not in self.experiment.levels:
            raise NotFound(f"payload.level: unknown level {payload.level!r} in experiment {self.experiment.name!r}")
        sim = None
        if ev.type in ("placement", "illegal_click"):
            sim = self._simulate(payload)
        dig = digest(ev.type, ev.client_ms, ev.payload)
        for attempt in range(2):
            try:
                with self.tx() as db:
                    s = self.session(db, session_id, token, lock=True)
                    old = db.scalar(sa.select(Event).where(Event.session_id == s.id, Event.seq == ev.seq))
                    if old is not None:
                        if old.digest == dig:
                            return json.loads(old.ack)
                        raise Conflict(f"seq {ev.seq} is already used by a different event (type {old.type!r})")
                    if ev.seq != s.next_seq:
                        raise Conflict(f"seq {ev.seq} is out of order; expected {s.next_seq}", expected=s.next_seq)
                    now = self.clock()
                    e = Event(session_id=s.id, seq=ev.seq, type=ev.type, client_ms=ev.client_ms, server_time=now)
                    e.payload = json.dumps(ev.payload, sort_keys=True)
                    e.digest = dig
                    e.ack = "{}"
                    db.add(e)
                    db.flush()
                    result = flow.apply(self.experiment, db, s, e, payload, sim, now)
                    s.next_seq = ev.seq + 1
                    ack = {"seq": ev.seq, "stored": True, "event_id": e.id, "server_time": now, **result}
                    e.ack = json.dumps(ack, sort_keys=True)
                # Committed: only now is it acknowledged.
                return ack
            except sa.exc.IntegrityError:
                # The same seq committed by a concurrent request: answer as to a replay.
                if attempt == 1:
                    raise
        raise AssertionError("unreachable")

    def _simulate(self, p: Any) -> dict[str, Any]:
        entry = self.experiment.levels[p.level]
        if p.tool not in entry.level.tools:
            raise NotFound(
                f"payload.tool: level {p.level!r} has no tool {p.tool!r}; it has {sorted(entry.level.tools)}"
            )
        legal = check_placement(entry.level, p.tool, (p.x, p.y)).legal
        success = simulate(entry.level, p.tool, (p.x, p.y), final_state=False).success if legal else None
        return {"legal": legal, "success": success}

    def complete(self, session_id: str, token: str | None, next_seq: int) -> dict[str, Any]:
        """The completion code, once the session has ended and every event the page sent is stored."""
        with self.tx() as db:
            s = self.session(db, session_id, token, lock=True)
            if next_seq != s.next_seq:
                raise Conflict(
                    f"not every event is stored yet: the page has sent up to seq {next_seq - 1}, "
                    f"the server has up to {s.next_seq - 1}",
                    expected=s.next_seq,
                )
            if s.status == "active":
                raise Conflict("the session has not ended; finish the debrief or withdraw first")
            code = self.experiment.config["codes"][s.status if s.status != "completed" else "completion"]
            s.completion_code = code
            return {"status": s.status, "code": code, "redirect": self.experiment.config["redirect"].format(code=code)}

    # -- admin --------------------------------------------------------------------------------

    def delete_participant(self, pseudonym: str, reason: str) -> dict[str, Any]:
        """Delete everything stored about one participant, leaving an audit record."""
        with self.tx() as db:
            p = db.scalar(sa.select(Participant).where(Participant.pseudonym == pseudonym))
            if p is None:
                raise NotFound(f"no participant {pseudonym!r}")
            s = db.scalar(sa.select(Session).where(Session.participant_id == p.id))
            n = 0
            if s is not None:
                n = db.scalar(sa.select(sa.func.count()).select_from(Event).where(Event.session_id == s.id))
                for model in (Placement, Event):
                    db.execute(sa.delete(model).where(model.session_id == s.id))
                flow.delete_session(db, s)
            detail = {"pseudonym": pseudonym, "study_id": p.study_id, "events_deleted": n, "reason": reason[:500]}
            db.execute(sa.delete(Participant).where(Participant.id == p.id))
            db.add(Audit(time=self.clock(), action="delete_participant", detail=json.dumps(detail, sort_keys=True)))
            return detail
