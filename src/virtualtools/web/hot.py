"""The hot path of recording an event: placements and context events in three SQL statements.

Most events a session sends are placements and context events (heartbeats, focus, ...), and
what they need of the session is small: its next seq, its status and the level it is at (with
the count of attempts so far). :class:`HotCache` keeps that per session as last *committed*
(it is updated only after the commit, so it never holds the state of a rolled-back
transaction), and :func:`record` stores such an event with SQLAlchemy Core:

    UPDATE sessions SET next_seq = n + 1 WHERE id = :sid AND next_seq = n   -- the guard
        [AND active_page = :page]                                           -- a page's event
    INSERT INTO events ...
    INSERT INTO placements ...                                              -- placements only

The guard verifies the cached state inside the transaction: every event stored for a session
(by this server or another on the same database) raises its next_seq, so a session whose
next_seq is still the cached one has had no event since the cache was filled, and its status,
level and attempts are the cached ones (the re-simulation changes only outcomes and whether a
level is solved, which these events do not read). With the page in the guard, an event of a
page that another page has superseded never takes this path (the general one flags it). On
PostgreSQL the UPDATE also takes the
row lock the slow path's SELECT ... FOR UPDATE took. When the guard matches no row, nothing
was changed and the event takes the general path (store._EventJob), which reads the session
from the database and refills the cache.
"""

from __future__ import annotations

import json
import secrets
import threading
from dataclasses import dataclass
from typing import Any

import sqlalchemy as sa

from .flow import placement_row
from .models import Event, Placement, Session
from .schemas import CONTEXT_TYPES

MAX_ENTRIES = 50_000  # sessions cached at most (an entry is ~200 bytes); past it, start again

_S = Session.__table__
_BUMP = (
    sa.update(_S)
    .where(_S.c.id == sa.bindparam("b_sid"), _S.c.next_seq == sa.bindparam("b_seq"))
    .values(next_seq=sa.bindparam("b_next"))
)
_BUMP_CONTEXT = _BUMP.values(next_seq=sa.bindparam("b_next"), context=sa.bindparam("b_context"))
_BUMP_PAGE = _BUMP.where(_S.c.active_page == sa.bindparam("b_page"))
_BUMP_CONTEXT_PAGE = _BUMP_CONTEXT.where(_S.c.active_page == sa.bindparam("b_page"))
_INSERT_EVENT = sa.insert(Event.__table__)
_INSERT_PLACEMENT = sa.insert(Placement.__table__)


@dataclass(frozen=True, slots=True)
class Hot:
    """A session's state as last committed, as far as placements and context events need it."""

    token: str  # the session's token (so that a request's is checked without hashing)
    next_seq: int
    status: str
    level: str | None  # the level the session is at (None: not at a level stage)
    position: int  # that level's assignment position
    attempts: int  # legal placements on it so far
    active_page: str | None = None  # the page that plays the session


class HotCache:
    """Session id -> :class:`Hot`, shared by the request threads and the writer thread."""

    def __init__(self):
        self._d: dict[str, Hot] = {}
        self._lock = threading.Lock()

    def get(self, sid: str) -> Hot | None:
        return self._d.get(sid)

    def put(self, sid: str, hot: Hot) -> None:
        with self._lock:
            if len(self._d) >= MAX_ENTRIES and sid not in self._d:
                self._d.clear()
            self._d[sid] = hot

    def drop(self, sid: str) -> None:
        with self._lock:
            self._d.pop(sid, None)


def eligible(hot: Hot, token: str | None, ev: Any, payload: Any) -> bool:
    """Whether the event can take the hot path given the cached state (else the general
    path decides, with its messages for whatever is wrong)."""
    if ev.seq != hot.next_seq or token is None:
        return False
    if ev.page is not None and ev.page != hot.active_page:
        return False  # an older page's event: the general path stores it and flags it
    if not secrets.compare_digest(token.encode(), hot.token.encode()):
        return False
    if ev.type in CONTEXT_TYPES:
        return True
    if ev.type in ("placement", "illegal_click"):
        return (
            hot.status == "active"
            and hot.level is not None
            and payload.level == hot.level
            and payload.legal == (ev.type == "placement")
        )
    return False


def record(conn: sa.Connection, sid: str, hot: Hot, ev: Any, payload: Any, digest: str, now: float):
    """Store the event if the guard holds; returns (ack, the session's new :class:`Hot`), or
    None when the session is not as cached (nothing changed then)."""
    seq = ev.seq
    body = json.dumps(ev.payload, sort_keys=True)
    params = {"b_sid": sid, "b_seq": seq, "b_next": seq + 1}
    if ev.page is not None:
        params["b_page"] = ev.page
    if ev.type == "context":
        params["b_context"] = body
        r = conn.execute(_BUMP_CONTEXT if ev.page is None else _BUMP_CONTEXT_PAGE, params)
    else:
        r = conn.execute(_BUMP if ev.page is None else _BUMP_PAGE, params)
    if r.rowcount != 1:
        return None
    placement = ev.type in ("placement", "illegal_click")
    ack: dict[str, Any] = {"seq": seq, "stored": True, "server_time": now, "accepted": True}
    if placement:
        ack["server_outcome"] = "pending"
    row = None
    attempts = hot.attempts
    if placement:
        row = placement_row(sid, hot.position, hot.level, attempts, ev.type, ev.client_ms, payload)
        attempts += ev.type == "placement"
    event_id = insert_event(conn, sid, seq, ev.type, ev.client_ms, now, body, digest, ack, row, ev.page)
    new = Hot(hot.token, seq + 1, hot.status, hot.level, hot.position, attempts, hot.active_page)
    return {**ack, "event_id": event_id}, new


def insert_event(
    conn: sa.Connection,
    sid: str,
    seq: int,
    type_: str,
    client_ms: int | None,
    now: float,
    body: str,
    digest: str,
    ack: dict[str, Any],
    placement: dict[str, Any] | None,
    page: str | None = None,
) -> int:
    """INSERT the event (its ``ack`` stored without the event's own id, which a replay gets
    added back) and, for a placement, its ``placements`` row; returns the event's id."""
    row = {
        "session_id": sid,
        "seq": seq,
        "type": type_,
        "client_ms": client_ms,
        "server_time": now,
        "payload": body,
        "digest": digest,
        "ack": json.dumps(ack, sort_keys=True),
        "page": page,
    }
    event_id = conn.execute(_INSERT_EVENT, row).inserted_primary_key[0]
    if placement is not None:
        conn.execute(_INSERT_PLACEMENT, {**placement, "event_id": event_id})
    return event_id
