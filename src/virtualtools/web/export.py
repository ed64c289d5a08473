"""Exports: the placements in the published format (FullGameSuccessData.csv's columns first,
participant ids pseudonymised, then extra columns), the event log, the sessions, the audit."""

from __future__ import annotations

import csv
import io
import json
from typing import Any

import sqlalchemy as sa

from .models import Assignment, Audit, Event, Page, Participant, Placement, Session

# The published human data's columns, in its order (FullGameSuccessData.csv).
PUBLISHED = ["ID", "Trial", "AttemptNum", "Tool", "PosX", "PosY", "Time", "SuccessTrial", "TrialOrder", "SuccessPlace"]
EXTRA = [
    "session_id",
    "study_id",
    "stage",
    "variant",
    "level_hash",
    "engine_version",
    "client_success",
    "server_success",
    "outcomes_match",
    "event_seq",
    "server_time",
    "page",
    "hidden_ms",
]
EVENT_COLUMNS = ["pseudonym", "session_id", "seq", "type", "client_ms", "server_time", "payload", "ack", "page"]
SESSION_COLUMNS = [
    "pseudonym",
    "study_id",
    "session_id",
    "prolific_session_id",
    "experiment",
    "status",
    "stage_index",
    "stages",
    "created_at",
    "next_seq",
    "completion_code",
    "pages",
    "context",
]
MAPPING_COLUMNS = ["pseudonym", "study_id", "prolific_pid", "prolific_session_id", "session_id", "status"]


def placement_rows(store, *, stages: tuple[str, ...] = ("main",), pseudonym: str | None = None) -> list[dict[str, Any]]:
    """One row per legal placement on the given stages' levels, in the published format (of
    one participant's, with ``pseudonym``).

    Placements still awaiting the server's re-simulation are re-simulated first, here, so
    the export never lacks a server outcome (one this experiment's levels cannot give, of
    data recorded under another config, is left empty). ``hidden_ms`` is how long the page had
    been hidden on that level before the placement (the level's clock runs on meanwhile)."""
    store.resim.settle()
    q = (
        sa.select(Placement, Assignment, Participant, Session, Event)
        .join(Session, Session.id == Placement.session_id)
        .join(Participant, Participant.id == Session.participant_id)
        .join(Event, Event.id == Placement.event_id)
        .join(
            Assignment,
            sa.and_(Assignment.session_id == Placement.session_id, Assignment.position == Placement.position),
        )
        .where(Placement.client_legal, Assignment.stage.in_(stages))
        .order_by(Participant.id, Placement.position, Placement.attempt)
    )
    if pseudonym is not None:
        q = q.where(Participant.pseudonym == pseudonym)
    rows = []
    with store.tx() as db:
        order = trial_orders(db)
        away = hidden_times(db)
        for p, a, part, s, e in db.execute(q):
            rows.append(
                {
                    "ID": part.pseudonym,
                    "Trial": a.level,
                    "AttemptNum": p.attempt,
                    "Tool": p.tool,
                    "PosX": p.x,
                    "PosY": p.y,
                    "Time": p.client_ms,
                    "SuccessTrial": a.solved,
                    "TrialOrder": order[(a.session_id, a.position)],
                    # The server's outcome; the page's where the server could not re-simulate it.
                    "SuccessPlace": bool(p.server_success if p.server_legal is not None else p.client_success),
                    "session_id": s.id,
                    "study_id": part.study_id,
                    "stage": a.stage,
                    "variant": a.variant or "",
                    "level_hash": a.level_hash,
                    "engine_version": a.engine_version,
                    "client_success": p.client_success,
                    "server_success": p.server_success,
                    "outcomes_match": p.match,
                    "event_seq": e.seq,
                    "server_time": e.server_time,
                    "page": e.page or "",
                    "hidden_ms": hidden_before(away.get((a.session_id, a.level), []), p.client_ms),
                }
            )
    return rows


def hidden_times(db) -> dict[tuple[str, str], list[tuple[int, str]]]:
    """(session, level) -> the page's visibility changes on that level: (client ms, state)."""
    q = (
        sa.select(Event.session_id, Event.client_ms, Event.payload)
        .where(Event.type == "visibility")
        .order_by(Event.session_id, Event.seq)
    )
    out: dict[tuple[str, str], list[tuple[int, str]]] = {}
    for sid, ms, body in db.execute(q):
        try:
            payload = json.loads(body)
        except ValueError:
            continue
        if isinstance(payload, dict) and payload.get("level") and ms is not None:
            out.setdefault((sid, str(payload["level"])), []).append((int(ms), str(payload.get("state"))))
    return out


def hidden_before(changes: list[tuple[int, str]], t: int | None) -> int | str:
    """Milliseconds hidden before level time ``t`` from the visibility changes (in order)."""
    if t is None:
        return ""
    total, since = 0, None
    for ms, state in sorted(changes):
        if ms > t:
            break
        if state == "hidden" and since is None:
            since = ms
        elif state == "visible" and since is not None:
            total += ms - since
            since = None
    if since is not None:
        total += t - since
    return total


def trial_orders(db) -> dict[tuple[str, int], int]:
    """(session, position) -> TrialOrder as the published data numbers it: the level's index
    among the practice and main levels the participant played, from 0 (the playground is not
    counted: in FullGameSuccessData.csv the main levels start at 2, after two practice levels)."""
    q = sa.select(Assignment.session_id, Assignment.position, Assignment.stage).order_by(
        Assignment.session_id, Assignment.position
    )
    out: dict[tuple[str, int], int] = {}
    counted: dict[str, int] = {}
    for sid, pos, stage in db.execute(q):
        n = counted.get(sid, 0)
        out[(sid, pos)] = n if stage != "playground" else -1
        counted[sid] = n + (stage != "playground")
    return out


def event_rows(store, pseudonym: str | None = None) -> list[dict[str, Any]]:
    q = (
        sa.select(Event, Participant.pseudonym)
        .join(Session, Session.id == Event.session_id)
        .join(Participant, Participant.id == Session.participant_id)
        .order_by(Participant.id, Event.seq)
    )
    if pseudonym is not None:
        q = q.where(Participant.pseudonym == pseudonym)
    with store.tx() as db:
        return [
            {
                "pseudonym": pseudo,
                "session_id": e.session_id,
                "seq": e.seq,
                "type": e.type,
                "client_ms": e.client_ms,
                "server_time": e.server_time,
                "payload": e.payload,
                "ack": e.ack,
                "page": e.page or "",
            }
            for e, pseudo in db.execute(q)
        ]


def session_rows(store, *, mapping: bool = False) -> list[dict[str, Any]]:
    """One row per session; ``mapping`` adds the Prolific ids (for the admin page only)."""
    q = (
        sa.select(Session, Participant)
        .join(Participant, Participant.id == Session.participant_id)
        .order_by(Participant.id)
    )
    pages = sa.select(Page.session_id, sa.func.count()).group_by(Page.session_id)
    with store.tx() as db:
        opened = dict(db.execute(pages).all())
        out = []
        for s, p in db.execute(q):
            out.append(
                {
                    "pseudonym": p.pseudonym,
                    "study_id": p.study_id,
                    "session_id": s.id,
                    "prolific_session_id": s.prolific_session_id,
                    "experiment": s.experiment,
                    "status": s.status,
                    "stage_index": s.stage_index,
                    "stages": len(json.loads(s.plan)),
                    "created_at": s.created_at,
                    "next_seq": s.next_seq,
                    "completion_code": s.completion_code or "",
                    "pages": opened.get(s.id, 0),
                    "context": s.context or "",
                }
            )
            if mapping:
                out[-1]["prolific_pid"] = p.prolific_pid
        return out


def audit_rows(store) -> list[dict[str, Any]]:
    with store.tx() as db:
        return [
            {"time": a.time, "action": a.action, "detail": a.detail}
            for a in db.scalars(sa.select(Audit).order_by(Audit.id))
        ]


def to_csv(rows: list[dict[str, Any]], columns: list[str]) -> str:
    """CSV text with exactly ``columns`` (booleans as True/False, as the published file has them)."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=columns, lineterminator="\n", extrasaction="raise")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if r[k] is None else r[k]) for k in columns})
    return buf.getvalue()


def placements_csv(store, pseudonym: str | None = None) -> str:
    return to_csv(placement_rows(store, pseudonym=pseudonym), PUBLISHED + EXTRA)


def events_csv(store, pseudonym: str | None = None) -> str:
    return to_csv(event_rows(store, pseudonym), EVENT_COLUMNS)


def mapping_csv(store) -> str:
    """Pseudonym -> Prolific ids: the one file that re-identifies participants (data protection)."""
    return to_csv(session_rows(store, mapping=True), MAPPING_COLUMNS)


def level_rows(store, pseudonym: str) -> list[dict[str, Any]]:
    """One participant's levels as played: stage, level, variant, times, attempts, solved, time away."""
    q = (
        sa.select(Assignment)
        .join(Session, Session.id == Assignment.session_id)
        .join(Participant, Participant.id == Session.participant_id)
        .where(Participant.pseudonym == pseudonym)
        .order_by(Assignment.position)
    )
    counts = (
        sa.select(Placement.position, sa.func.count())
        .join(Session, Session.id == Placement.session_id)
        .join(Participant, Participant.id == Session.participant_id)
        .where(Participant.pseudonym == pseudonym, Placement.client_legal)
        .group_by(Placement.position)
    )
    with store.tx() as db:
        attempts = dict(db.execute(counts).all())
        away = hidden_times(db)
        rows = []
        for a in db.scalars(q):
            spent = None if a.started_at is None else ((a.ended_at or store.clock()) - a.started_at)
            changes = away.get((a.session_id, a.level), [])
            rows.append(
                {
                    "position": a.position,
                    "stage": a.stage,
                    "level": a.level,
                    "variant": a.variant or "",
                    "started": a.started_at is not None,
                    "seconds": "" if spent is None else round(spent, 1),
                    "attempts": attempts.get(a.position, 0),
                    "solved": a.solved,
                    "hidden_ms": hidden_before(changes, int(spent * 1000)) if changes and spent is not None else 0,
                }
            )
        return rows


def sessions_csv(store) -> str:
    return to_csv(session_rows(store), SESSION_COLUMNS)
