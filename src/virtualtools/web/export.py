"""Exports: the placements in the published format (FullGameSuccessData.csv's columns first,
participant ids pseudonymised, then extra columns), the event log, the sessions, the audit."""

from __future__ import annotations

import csv
import io
import json
from typing import Any

import sqlalchemy as sa

from .models import Assignment, Audit, Event, Participant, Placement, Session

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
]
EVENT_COLUMNS = ["pseudonym", "session_id", "seq", "type", "client_ms", "server_time", "payload", "ack"]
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
    "context",
]


def placement_rows(store, *, stages: tuple[str, ...] = ("main",)) -> list[dict[str, Any]]:
    """One row per legal placement on the given stages' levels, in the published format.

    Placements still awaiting the server's re-simulation are re-simulated first, here, so
    the export never lacks a server outcome (one this experiment's levels cannot give, of
    data recorded under another config, is left empty)."""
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
    rows = []
    with store.tx() as db:
        order = trial_orders(db)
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
                }
            )
    return rows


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


def event_rows(store) -> list[dict[str, Any]]:
    q = (
        sa.select(Event, Participant.pseudonym)
        .join(Session, Session.id == Event.session_id)
        .join(Participant, Participant.id == Session.participant_id)
        .order_by(Participant.id, Event.seq)
    )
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
            }
            for e, pseudo in db.execute(q)
        ]


def session_rows(store) -> list[dict[str, Any]]:
    q = (
        sa.select(Session, Participant)
        .join(Participant, Participant.id == Session.participant_id)
        .order_by(Participant.id)
    )
    with store.tx() as db:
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
                    "context": s.context or "",
                }
            )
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


def placements_csv(store) -> str:
    return to_csv(placement_rows(store), PUBLISHED + EXTRA)


def events_csv(store) -> str:
    return to_csv(event_rows(store), EVENT_COLUMNS)


def sessions_csv(store) -> str:
    return to_csv(session_rows(store), SESSION_COLUMNS)
