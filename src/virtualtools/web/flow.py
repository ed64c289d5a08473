"""The procedure, kept on the server (S1.1): which stage a session is at, what each event does
to it, and the derived rows (assignments, placements) each event writes. A reload asks for
the state and continues the same level, its clock still running (``elapsed_ms``)."""

from __future__ import annotations

import json
import time
from functools import lru_cache
from typing import Any

import sqlalchemy as sa
from sqlalchemy.orm import Session as DB

from .errors import Conflict
from .experiment import Experiment
from .models import Assignment, Event, Placement, Session
from .schemas import CONTEXT_TYPES

LEVEL_STAGES = ("playground", "practice", "main")

# Built once: building a statement costs more than running it (each event runs these).
_ASSIGNMENT_AT = sa.select(Assignment).where(
    Assignment.session_id == sa.bindparam("sid"), Assignment.position == sa.bindparam("pos")
)
_INSERT_ASSIGNMENT = sa.insert(Assignment.__table__)
_ATTEMPTS = (
    sa.select(sa.func.count())
    .select_from(Placement)
    .where(
        Placement.session_id == sa.bindparam("sid"), Placement.position == sa.bindparam("pos"), Placement.client_legal
    )
)


def create_assignments(exp: Experiment, db: DB, sid: str, plan: list[dict[str, Any]]) -> None:
    """One assignment per level in the plan, numbered in the order they are played (one
    executemany: a plan has ~30 levels, and ORM objects for them cost more than the rest of
    starting a session). The plan must have been numbered by :func:`number_levels`."""
    rows = [
        {
            "session_id": sid,
            "position": st["position"],
            "stage": st["stage"],
            "level": (e := exp.entry(st["level"])).name,
            "variant": e.variant,
            "level_hash": e.hash,
            "engine_version": exp.engine,
            "started_at": None,
            "ended_at": None,
            "solved": False,
        }
        for st in plan
        if st["stage"] in LEVEL_STAGES
    ]
    if rows:
        db.connection().execute(_INSERT_ASSIGNMENT, rows)


def number_levels(plan: list[dict[str, Any]]) -> None:
    """Give the plan's level stages their ``position`` (the order they are played), in place."""
    pos = 0
    for st in plan:
        if st["stage"] in LEVEL_STAGES:
            st["position"] = pos
            pos += 1


def delete_session(db: DB, s: Session) -> None:
    db.execute(sa.delete(Assignment).where(Assignment.session_id == s.id))
    db.execute(sa.delete(Session).where(Session.id == s.id))


def _current(db: DB, s: Session) -> tuple[dict[str, Any], Assignment | None]:
    plan = json.loads(s.plan)
    st = plan[min(s.stage_index, len(plan) - 1)]
    a = None
    if st["stage"] in LEVEL_STAGES:
        a = db.scalar(_ASSIGNMENT_AT, {"sid": s.id, "pos": st["position"]})
    return st, a


def _attempts(db: DB, a: Assignment) -> int:
    return int(db.scalar(_ATTEMPTS, {"sid": a.session_id, "pos": a.position}))


@lru_cache(maxsize=256)
def _level_json(exp_id: int, name: str, text: str) -> dict[str, Any]:
    return json.loads(text)


def _advance_check(exp: Experiment, stage: str, elapsed: float, attempts: int, solved: bool) -> tuple[bool, str]:
    """(may the participant move on, why not)."""
    cfg = exp.config
    if stage == "playground":
        pg = cfg["playground"]
        if elapsed < pg["min_seconds"]:
            return False, f"stay in the playground for at least {pg['min_seconds']:g} s"
        if attempts < pg["min_placements"]:
            return False, f"place at least {pg['min_placements']} tools in the playground"
        return True, ""
    if solved:
        return True, ""
    if stage == "practice":
        limit = cfg["practice"]["time_limit_s"]
        return (elapsed >= limit), "solve this practice level to go on"
    return (elapsed >= cfg["time_limit_s"]), f"solve the level or wait until {cfg['time_limit_s']:g} s have passed"


def state(exp: Experiment, db: DB, s: Session, now: float | None = None) -> dict[str, Any]:
    """What the page needs to show the session's current stage."""
    now = time.time() if now is None else now
    st, a = _current(db, s)
    plan = json.loads(s.plan)
    mains = [p for p in plan if p["stage"] == "main"]
    done = sum(1 for i, p in enumerate(plan) if p["stage"] == "main" and i < s.stage_index)
    elapsed = max(0.0, now - s.stage_started_at)
    out: dict[str, Any] = {
        "status": s.status,
        "stage": st["stage"] if s.status == "active" else "end",
        "stage_index": s.stage_index,
        "next_seq": s.next_seq,
        "elapsed_ms": int(elapsed * 1000),
        "progress": {"main_done": done, "main_total": len(mains)},
        "texts": exp.config["texts"],
        "texts_html": exp.texts_html,
    }
    if a is not None and s.status == "active":
        e = exp.entry(a.level)
        attempts = _attempts(db, a)
        ok, why = _advance_check(exp, a.stage, elapsed, attempts, a.solved)
        limit = exp.config["practice"]["time_limit_s"] if a.stage == "practice" else exp.config["time_limit_s"]
        out.update(
            level=a.level,
            level_json=_level_json(id(exp), a.level, e.level.to_json()),
            position=a.position,
            attempts=attempts,
            solved=a.solved,
            can_advance=ok,
            advance_blocked_by=None if ok else why,
            time_limit_s=None if a.stage == "playground" else limit,
            playground=exp.config["playground"] if a.stage == "playground" else None,
        )
    return out


def _move_on(db: DB, s: Session, a: Assignment | None, now: float) -> None:
    if a is not None:
        a.ended_at = now
    s.stage_index += 1
    s.stage_started_at = now
    # What is changed is flushed with the rest of the batch at the commit (the lookup does not
    # depend on it: _current goes by s.plan and s.stage_index).
    with db.no_autoflush:
        _, nxt = _current(db, s)
    if nxt is not None:
        nxt.started_at = now


def at_level(db: DB, s: Session) -> tuple[str | None, int, int]:
    """(level, assignment position, legal placements so far) of the level the session is at,
    or (None, -1, 0) outside the level stages (what the hot path caches, hot.py). Placements
    are inserted with Core, never pending in the ORM session, so nothing needs flushing first."""
    with db.no_autoflush:
        _, a = _current(db, s)
        if a is None:
            return None, -1, 0
        return a.level, a.position, _attempts(db, a)


def unsettled(db: DB, s: Session) -> bool:
    """Whether the session's current level has placements the server has not re-simulated yet."""
    _, a = _current(db, s)
    if a is None:
        return False
    q = sa.select(Placement.id).where(
        Placement.session_id == s.id, Placement.position == a.position, Placement.server_legal.is_(None)
    )
    return db.scalar(q.limit(1)) is not None


def apply(
    exp: Experiment, db: DB, s: Session, e: Event, payload: Any, now: float
) -> tuple[dict[str, Any], dict[str, Any] | None]:
    """Apply one (validated, not yet committed) event to the session; return what the
    acknowledgement reports, and for a placement or illegal click its ``placements`` row
    (:func:`placement_row`; the caller inserts it after the event).

    An event the flow does not expect here (a stale page's placement on a level the session has
    left, a second consent, anything after the end) changes nothing, but it is stored all the
    same, with ``accepted: false`` and the reason in its acknowledgement: nothing a participant
    did is lost, and the page that sent it learns it is out of step (it then fetches the state)."""
    t = e.type
    if t in CONTEXT_TYPES:
        if t == "context":
            s.context = e.payload
        return {"accepted": True}, None
    if s.status != "active":
        return _off(f"the session has ended ({s.status}); a {t!r} event changes nothing")
    if t == "withdraw":
        s.status = "withdrawn"
        return {"accepted": True, "status": s.status}, None
    st, a = _current(db, s)
    stage = st["stage"]
    if t == "consent":
        if stage != "consent":
            return _off(_unexpected(stage, "consent", t))
        if payload.agree:
            _move_on(db, s, None, now)
        else:
            s.status = "no_consent"
        return {"accepted": True, "status": s.status}, None
    if t == "instructions_done":
        if stage != "instructions":
            return _off(_unexpected(stage, "instructions", t))
        _move_on(db, s, None, now)
        return {"accepted": True}, None
    if t == "debrief_done":
        if stage != "debrief":
            return _off(_unexpected(stage, "debrief", t))
        s.status = "completed"
        return {"accepted": True, "status": s.status}, None
    if a is None:
        return _off(f"a {t!r} event needs a level, but the session is at the {stage!r} stage")
    if payload.level != a.level:
        return _off(f"payload.level: the session is at level {a.level!r}, not {payload.level!r}")
    if t in ("placement", "illegal_click"):
        return _placement(db, a, e, payload)  # (result, row)
    if t == "advance":
        elapsed = now - s.stage_started_at
        ok, why = _advance_check(exp, a.stage, elapsed, _attempts(db, a), a.solved)
        if not ok:
            return {"accepted": False, "reason": why}, None
        if a.stage == "practice" and not a.solved:
            s.status = "screened_out"
            a.ended_at = now
            return {"accepted": True, "status": s.status}, None
        _move_on(db, s, a, now)
        return {"accepted": True}, None
    return {"accepted": True}, None  # reset, success_seen: recorded in the log only


def _off(reason: str) -> tuple[dict[str, Any], None]:
    """An event stored but not applied: out of step with the session (see :func:`apply`)."""
    return {"accepted": False, "out_of_step": True, "reason": reason}, None


def _unexpected(stage: str, want: str, t: str) -> str:
    return f"a {t!r} event belongs to the {want!r} stage; the session is at {stage!r}"


def _placement(db: DB, a: Assignment, e: Event, p: Any) -> tuple[dict[str, Any], dict[str, Any]]:
    client_legal = e.type == "placement"
    if p.legal != client_legal:  # a malformed request, not a participant's action: refused
        raise Conflict(
            f"payload.legal is {p.legal} but a {e.type!r} event is a{' legal' if client_legal else 'n illegal'} click"
        )
    # The server's outcome (server_legal, server_success, match) is filled in by the
    # re-simulation after the commit (resim.py); the level becomes solved then.
    row = placement_row(a.session_id, a.position, a.level, _attempts(db, a), e.type, e.client_ms, p)
    return {"accepted": True, "server_outcome": "pending"}, row


def placement_row(
    sid: str, position: int, level: str, attempts: int, type_: str, client_ms: int | None, p: Any
) -> dict[str, Any]:
    """The ``placements`` row of a placement or illegal click (its ``event_id`` to be added),
    the server's outcome pending."""
    legal = type_ == "placement"
    return {
        "session_id": sid,
        "position": position,
        "level": level,
        "attempt": attempts if legal else -1,
        "tool": p.tool,
        "x": p.x,
        "y": p.y,
        "client_ms": client_ms,
        "client_legal": legal,
        "client_success": p.success if legal else None,
        "server_legal": None,
        "server_success": None,
        "match": None,
    }
