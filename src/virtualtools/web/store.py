"""The experiment store: sessions, the append-only event log and what is derived from it.

An event is acknowledged only after the transaction that appends it (and updates the derived
tables and the session's flow) has committed. The same event sent again (same session, seq and
content) gets its original acknowledgement back; a seq beyond the next expected one is a gap,
and a different event at a used seq a collision (409 both, with the expected number, so that
the page renumbers what it holds and sends it again: nothing is dropped).

One page plays a session at a time (docs/experiments.md, "One page at a time"): every start of
the session (a reload, a second tab, another device) gives the page that made it a new page
id, recorded in ``pages``, and makes it the session's active page. An event of an older page
is stored all the same (nothing a participant did is lost), and its acknowledgement says
``superseded``: that page then stops taking input and says so.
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

from . import flow
from .commit import GroupCommitter
from .db import open_engine
from .errors import Conflict, Forbidden, NotFound
from .experiment import Experiment
from .hot import Hot, HotCache, eligible, insert_event, record
from .models import Audit, Event, Page, Participant, Placement, Session, Setting
from .resim import Resimulator
from .schemas import PAYLOADS, EventIn, StartRequest, parse


def digest(type_: str, client_ms: int | None, payload: dict[str, Any], page: str | None = None) -> str:
    """What makes two events the same event (two pages' identical heartbeats are two events)."""
    what = [type_, client_ms, payload] if page is None else [type_, client_ms, payload, page]
    body = json.dumps(what, sort_keys=True, separators=(",", ":"))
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
        self.committer = GroupCommitter(self.tx, after_commit=self._after_commit)
        self.hot = HotCache()
        self.resim = Resimulator(self)

    def _secret(self) -> str:
        # Kept in the database: a restarted server still accepts the sessions it started.
        with self.tx() as db:
            row = db.get(Setting, "session_secret")
            if row is None:
                row = Setting(key="session_secret", value=secrets.token_hex(16))
                db.add(row)
            return row.value

    def close(self) -> None:
        """Stop the writer (after what is queued) and the re-simulation worker; close the database."""
        self.committer.close()
        self.resim.stop()
        self.engine.dispose()

    @contextlib.contextmanager
    def tx(self):
        with self._lock, self.Session.begin() as db:
            yield db

    # -- sessions -----------------------------------------------------------------------------

    def start(self, data: dict[str, Any]) -> dict[str, Any]:
        """Start or resume the session of (STUDY_ID, PROLIFIC_PID); returns its id, token and
        state (group-committed like events; the state's ``solved`` may precede re-simulations
        still pending, which :meth:`state` settles)."""
        return self.committer.run(self._start_job(parse(StartRequest, data)))

    async def start_async(self, data: Any) -> dict[str, Any]:
        """:meth:`start` for an event loop."""
        import asyncio

        req = data if isinstance(data, StartRequest) else parse(StartRequest, data)
        return await asyncio.wrap_future(self.committer.submit(self._start_job(req)))

    def _start_job(self, req: StartRequest) -> Callable[[DB], dict[str, Any]]:
        def job(db: DB) -> dict[str, Any]:
            # Two first requests of the same participant in one batch: the second finds the
            # first's session (inserted with Core, at once); from two servers at once, the group committer
            # retries the loser on the IntegrityError, and it resumes.
            s = self._find(db, req.STUDY_ID, req.PROLIFIC_PID)
            resumed = s is not None
            if s is None:
                s = self._create(db, req)
            elif self.experiment.config["resume"] == "refuse" and s.status == "active":
                raise Conflict("this study does not allow resuming a session; please return it on Prolific")
            page = self._open_page(db, s, resumed)
            out = {"session_id": s.id, "token": session_token(self.secret, s.id), "resumed": resumed, "page": page}
            out["state"] = flow.state(self.experiment, db, s, self.clock())
            return out

        return job

    def _open_page(self, db: DB, s: Session, resumed: bool) -> str:
        """A new page id for the page that (re)opened ``s``, recorded and made the active one;
        a page that had it before is superseded from now on."""
        page = secrets.token_hex(8)
        conn = db.connection()
        conn.execute(_INSERT_PAGE, {"session_id": s.id, "page": page, "opened_at": self.clock(), "resumed": resumed})
        conn.execute(_OPEN_PAGE, {"o_sid": s.id, "o_page": page})
        s.active_page = page  # the copy flow.state reads (a resumed one's ORM writes it again at the commit)
        self.hot.drop(s.id)
        return page

    def page(self, session_id: str, token: str | None) -> dict[str, Any]:
        """Which page is the session's active one (pages that are not stop taking input)."""
        with self.tx() as db:
            s = self.session(db, session_id, token)
            return {"active_page": s.active_page, "status": s.status, "next_seq": s.next_seq}

    def _find(self, db: DB, study: str, pid: str) -> Session | None:
        q = sa.select(Session).join(Participant).where(Participant.study_id == study, Participant.prolific_pid == pid)
        return db.scalar(q)

    def _create(self, db: DB, req: StartRequest) -> Session:
        # Core statements: ORM objects for a participant, a session and ~30 assignments cost
        # more than the rest of starting a session.
        now = self.clock()
        conn = db.connection()
        participant = {
            "study_id": req.STUDY_ID,
            "prolific_pid": req.PROLIFIC_PID,
            "pseudonym": secrets.token_hex(8),
            "created_at": now,
        }
        pid = conn.execute(_INSERT_PARTICIPANT, participant).inserted_primary_key[0]
        conn.execute(_PSEUDONYM, {"p_id": pid, "p_name": f"Subj_{pid}"})
        plan = self.experiment.plan(random.Random(self._rng.getrandbits(64)))
        sid = secrets.token_hex(12)
        flow.number_levels(plan)
        row = {
            "id": sid,
            "participant_id": pid,
            "prolific_session_id": req.SESSION_ID,
            "experiment": self.experiment.name,
            "created_at": now,
            "status": "active",
            "plan": json.dumps(plan),
            "stage_index": 0,
            "stage_started_at": now,
            "next_seq": 0,
            "completion_code": None,
            "context": None,
            "active_page": None,
        }
        conn.execute(_INSERT_SESSION, row)  # first: the assignments refer to it
        flow.create_assignments(self.experiment, db, sid, plan)
        # The row as inserted, for flow.state to read: a transient object, never added to
        # this ORM session (so not written again), rather than loading it back.
        return Session(**row)

    def session(self, db: DB, session_id: str, token: str | None, *, lock: bool = False) -> Session:
        if session_id in db.info.get("hot", ()):
            # The hot path (hot.py) changed the row with Core in this transaction: flush what
            # the ORM holds, then load the row as it is now.
            s = db.get(Session, session_id, with_for_update=lock, populate_existing=True)
        else:
            # Nothing else pending affects this row: a copy already loaded in this transaction
            # keeps its (newer) values, and the batch's changes are flushed once, at the commit.
            with db.no_autoflush:
                s = db.get(Session, session_id, with_for_update=lock)
        if s is None:
            raise NotFound(f"no session {session_id!r}")
        if token is None or not secrets.compare_digest(token.encode(), session_token(self.secret, session_id).encode()):
            raise Forbidden(f"the session token does not belong to session {session_id!r}")
        return s

    def state(self, session_id: str, token: str | None) -> dict[str, Any]:
        """Where the session is: stage, level, seconds on it, attempts, next seq, status."""
        # Whether the level is solved depends on the server's outcomes of its placements.
        with self.tx() as db:
            self.session(db, session_id, token)
        self.resim.settle(session_id)
        with self.tx() as db:
            return flow.state(self.experiment, db, self.session(db, session_id, token), self.clock())

    # -- events -------------------------------------------------------------------------------

    def append(self, session_id: str, token: str | None, data: Any) -> dict[str, Any]:
        """Validate, apply and store one event; return its acknowledgement (after the commit).

        A placement's server outcome is not in it: it is re-simulated after the commit
        (:mod:`.resim`); moving on from a level settles the level's placements first."""
        job = self._job(session_id, token, data)
        for _ in range(3):
            if job.settle_first:
                self.resim.settle(session_id)
            ack = self.committer.run(job)
            if ack is not _UNSETTLED:
                return ack
        raise Conflict("placements of this level are still being re-simulated; send the event again")

    async def append_async(self, session_id: str, token: str | None, data: Any) -> dict[str, Any]:
        """:meth:`append` for an event loop: waits for the group commit without a thread."""
        import asyncio

        job = self._job(session_id, token, data)
        for _ in range(3):
            if job.settle_first:
                await asyncio.to_thread(self.resim.settle, session_id)
            ack = await asyncio.wrap_future(self.committer.submit(job))
            if ack is not _UNSETTLED:
                return ack
        raise Conflict("placements of this level are still being re-simulated; send the event again")

    def _job(self, session_id: str, token: str | None, data: Any) -> _EventJob:
        # The server passes the EventIn it has already validated.
        ev = data if isinstance(data, EventIn) else parse(EventIn, data)
        payload = parse(PAYLOADS[ev.type], ev.payload, "payload.") if ev.type in PAYLOADS else None
        if payload is not None and hasattr(payload, "level") and payload.level not in self.experiment.levels:
            raise NotFound(f"payload.level: unknown level {payload.level!r} in experiment {self.experiment.name!r}")
        if ev.type in ("placement", "illegal_click"):
            tools = self.experiment.levels[payload.level].level.tools
            if payload.tool not in tools:
                raise NotFound(
                    f"payload.tool: level {payload.level!r} has no tool {payload.tool!r}; it has {sorted(tools)}"
                )
        return _EventJob(self, session_id, token, ev, payload)

    def outcome(self, session_id: str, token: str | None, seq: int) -> dict[str, Any]:
        """The server's outcome of the placement (or illegal click) stored at ``seq``,
        re-simulated now if it is still pending."""
        with self.tx() as db:
            self.session(db, session_id, token)
        self.resim.settle(session_id)
        with self.tx() as db:
            q = sa.select(Placement).join(Event, Event.id == Placement.event_id)
            p = db.scalar(q.where(Event.session_id == session_id, Event.seq == seq))
            if p is None:
                raise NotFound(f"session {session_id!r} has no placement at seq {seq}")
            return {"server_legal": p.server_legal, "server_success": p.server_success, "match": p.match}

    def _after_commit(self, acks: list[Any]) -> None:
        if any(isinstance(a, dict) and a.get("server_outcome") == "pending" for a in acks):
            self.resim.notify()

    def complete(
        self,
        session_id: str,
        token: str | None,
        next_seq: int,
        *,
        page: str | None = None,
        events: int | None = None,
        placements: int | None = None,
    ) -> dict[str, Any]:
        """The completion code, once the session has ended and every event the page made is
        stored: counted by page (``events``, ``placements``: legal and illegal clicks) when the
        page names itself, else by the page's next seq."""
        with self.tx() as db:
            s = self.session(db, session_id, token, lock=True)
            if page is not None and (events is not None or placements is not None):
                have = dict(db.execute(_PAGE_COUNTS, {"c_sid": s.id, "c_page": page}).all())
                clicks = have.get("placement", 0) + have.get("illegal_click", 0)
                stored = {"events": sum(have.values()), "placements": clicks}
                for what, made in (("events", events), ("placements", placements)):
                    if made is not None and stored[what] != made:
                        raise Conflict(
                            f"not every {what[:-1]} of this page is stored yet: the page made {made}, "
                            f"the server holds {stored[what]}",
                            expected=s.next_seq,
                        )
            elif next_seq != s.next_seq:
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

    def delete_by_prolific_id(self, prolific_pid: str, study: str | None, reason: str) -> dict[str, Any]:
        """:meth:`delete_participant` of the participant with this Prolific ID (in ``study``)."""
        with self.tx() as db:
            q = sa.select(Participant.pseudonym, Participant.study_id).where(Participant.prolific_pid == prolific_pid)
            if study is not None:
                q = q.where(Participant.study_id == study)
            found = db.execute(q).all()
        if not found:
            raise NotFound(
                f"no participant with Prolific ID {prolific_pid!r}" + (f" in study {study!r}" if study else "")
            )
        if len(found) > 1:
            raise Conflict(
                f"Prolific ID {prolific_pid!r} took part in {len(found)} studies ({sorted(s for _, s in found)}); "
                "name one with ?study=STUDY_ID"
            )
        return self.delete_participant(found[0][0], reason)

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
                for model in (Placement, Event, Page):
                    db.execute(sa.delete(model).where(model.session_id == s.id))
                flow.delete_session(db, s)
                self.hot.drop(s.id)
            detail = {"pseudonym": pseudonym, "study_id": p.study_id, "events_deleted": n, "reason": reason[:500]}
            db.execute(sa.delete(Participant).where(Participant.id == p.id))
            db.add(Audit(time=self.clock(), action="delete_participant", detail=json.dumps(detail, sort_keys=True)))
            return detail


_INSERT_PARTICIPANT = sa.insert(Participant.__table__)
_PSEUDONYM = (
    sa.update(Participant.__table__)
    .where(Participant.__table__.c.id == sa.bindparam("p_id"))
    .values(pseudonym=sa.bindparam("p_name"))
)
_INSERT_SESSION = sa.insert(Session.__table__)
_OPEN_PAGE = (
    sa.update(Session.__table__)
    .where(Session.__table__.c.id == sa.bindparam("o_sid"))
    .values(active_page=sa.bindparam("o_page"))
)
_INSERT_PAGE = sa.insert(Page.__table__)
_PAGE_COUNTS = (
    sa.select(Event.type, sa.func.count())
    .where(Event.session_id == sa.bindparam("c_sid"), Event.page == sa.bindparam("c_page"))
    .group_by(Event.type)
)
_UNSETTLED = object()  # an advance met placements not yet re-simulated: settle them, then again


class _EventJob:
    """One event's work inside the group commit's transaction (``job(db)`` -> its ack)."""

    def __init__(self, store: Store, session_id: str, token: str | None, ev: EventIn, payload: Any):
        self.store, self.session_id, self.token, self.ev, self.payload = store, session_id, token, ev, payload
        self.digest = digest(ev.type, ev.client_ms, ev.payload, ev.page)
        # Moving on needs the server's outcomes of the level's placements (was it solved?).
        self.settle_first = ev.type == "advance"

    def __call__(self, db: DB) -> dict[str, Any] | object:
        store, ev = self.store, self.ev
        self.after = None  # the session's Hot to cache once the transaction has committed
        hot = store.hot.get(self.session_id)
        if hot is not None and eligible(hot, self.token, ev, self.payload):
            done = record(db.connection(), self.session_id, hot, ev, self.payload, self.digest, store.clock())
            if done is not None:
                db.info.setdefault("hot", set()).add(self.session_id)
                ack, self.after = done
                return ack
        s = store.session(db, self.session_id, self.token, lock=True)
        if ev.seq < s.next_seq:
            # Every seq below next_seq is stored: a replay, or a different event at a used seq.
            old = db.scalar(sa.select(Event).where(Event.session_id == s.id, Event.seq == ev.seq))
            if old is not None and old.digest == self.digest:
                return {**json.loads(old.ack), "event_id": old.id}
            # Another page's event took the number: the page renumbers from ``expected``.
            raise Conflict(
                f"seq {ev.seq} is already used by a different event (type {old and old.type!r}); send it as seq "
                f"{s.next_seq}",
                expected=s.next_seq,
            )
        if ev.seq != s.next_seq:
            raise Conflict(f"seq {ev.seq} is out of order; expected {s.next_seq}", expected=s.next_seq)
        if self.settle_first and flow.unsettled(db, s):
            return _UNSETTLED
        now = store.clock()
        # Only what flow.apply reads; the row itself is inserted with Core below (no ORM
        # flush per event: the session's and assignments' changes go in the commit's flush).
        e = Event(session_id=s.id, seq=ev.seq, type=ev.type, client_ms=ev.client_ms, server_time=now)
        e.payload = json.dumps(ev.payload, sort_keys=True)
        result, placement = flow.apply(store.experiment, db, s, e, self.payload, now)
        s.next_seq = ev.seq + 1
        ack = {"seq": ev.seq, "stored": True, "server_time": now, **result}
        if ev.page is not None and s.active_page is not None and ev.page != s.active_page:
            ack["superseded"] = True  # stored, but this page is no longer the one that plays
        conn = db.connection()
        event_id = insert_event(
            conn, s.id, ev.seq, ev.type, ev.client_ms, now, e.payload, self.digest, ack, placement, ev.page
        )
        level, position, attempts = flow.at_level(db, s)
        self.after = Hot(self.token, s.next_seq, s.status, level, position, attempts, s.active_page)
        return {**ack, "event_id": event_id}

    def committed(self) -> None:
        """Called by the group committer once the transaction that ran this job committed."""
        if self.after is not None:
            self.store.hot.put(self.session_id, self.after)
