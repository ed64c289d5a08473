"""The experiment store's tables. ``events`` is the append-only log and the source of truth;
``participants``, ``sessions``, ``assignments`` and ``placements`` are derived from it in the
same transaction that appends each event; ``audit`` records deletions and other admin acts."""

from __future__ import annotations

from sqlalchemy import Boolean, Float, ForeignKey, Integer, String, Text, UniqueConstraint
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column, relationship


class Base(DeclarativeBase):
    pass


class Participant(Base):
    __tablename__ = "participants"
    __table_args__ = (UniqueConstraint("study_id", "prolific_pid", name="uq_participant"),)

    id: Mapped[int] = mapped_column(Integer, primary_key=True, autoincrement=True)
    study_id: Mapped[str] = mapped_column(String(128))
    prolific_pid: Mapped[str] = mapped_column(String(128))
    # What exports show instead of the Prolific id.
    pseudonym: Mapped[str] = mapped_column(String(32), unique=True)
    created_at: Mapped[float] = mapped_column(Float)


class Session(Base):
    __tablename__ = "sessions"

    id: Mapped[str] = mapped_column(String(64), primary_key=True)
    participant_id: Mapped[int] = mapped_column(ForeignKey("participants.id", ondelete="CASCADE"), unique=True)
    prolific_session_id: Mapped[str] = mapped_column(String(128))
    experiment: Mapped[str] = mapped_column(String(128))
    created_at: Mapped[float] = mapped_column(Float)
    # active, completed, no_consent, withdrawn, screened_out
    status: Mapped[str] = mapped_column(String(32), default="active")
    # The flow: index into the session's plan (a JSON list of stages) and when it began.
    plan: Mapped[str] = mapped_column(Text)
    stage_index: Mapped[int] = mapped_column(Integer, default=0)
    stage_started_at: Mapped[float] = mapped_column(Float)
    next_seq: Mapped[int] = mapped_column(Integer, default=0)
    completion_code: Mapped[str | None] = mapped_column(String(64), nullable=True)
    context: Mapped[str | None] = mapped_column(Text, nullable=True)
    # The page (a tab or a device) that opened the session last: the one that may play. Events
    # of an older page are still stored, and their acknowledgement tells that page to stop.
    active_page: Mapped[str | None] = mapped_column(String(32), nullable=True)


class Event(Base):
    __tablename__ = "events"
    __table_args__ = (UniqueConstraint("session_id", "seq", name="uq_event_seq"),)

    id: Mapped[int] = mapped_column(Integer, primary_key=True, autoincrement=True)
    session_id: Mapped[str] = mapped_column(ForeignKey("sessions.id", ondelete="CASCADE"), index=True)
    seq: Mapped[int] = mapped_column(Integer)
    type: Mapped[str] = mapped_column(String(32))
    client_ms: Mapped[int | None] = mapped_column(Integer, nullable=True)
    server_time: Mapped[float] = mapped_column(Float)
    payload: Mapped[str] = mapped_column(Text)
    # sha256 of (type, client_ms, payload): tells a replay from a different event at that seq.
    digest: Mapped[str] = mapped_column(String(64))
    # The acknowledgement sent back, returned again verbatim to a replay.
    ack: Mapped[str] = mapped_column(Text)
    # The page that sent it (None: the server itself, or a client that names no page).
    page: Mapped[str | None] = mapped_column(String(32), nullable=True)


class Assignment(Base):
    __tablename__ = "assignments"
    __table_args__ = (UniqueConstraint("session_id", "position", name="uq_assignment"),)

    id: Mapped[int] = mapped_column(Integer, primary_key=True, autoincrement=True)
    session_id: Mapped[str] = mapped_column(ForeignKey("sessions.id", ondelete="CASCADE"), index=True)
    position: Mapped[int] = mapped_column(Integer)  # the level's place among all levels played
    stage: Mapped[str] = mapped_column(String(32))  # playground, practice, main
    level: Mapped[str] = mapped_column(String(128))
    variant: Mapped[str | None] = mapped_column(String(32), nullable=True)
    level_hash: Mapped[str] = mapped_column(String(64))
    engine_version: Mapped[str] = mapped_column(String(128))
    started_at: Mapped[float | None] = mapped_column(Float, nullable=True)
    ended_at: Mapped[float | None] = mapped_column(Float, nullable=True)
    solved: Mapped[bool] = mapped_column(Boolean, default=False)


class Placement(Base):
    __tablename__ = "placements"

    id: Mapped[int] = mapped_column(Integer, primary_key=True, autoincrement=True)
    event_id: Mapped[int] = mapped_column(ForeignKey("events.id", ondelete="CASCADE"), unique=True)
    session_id: Mapped[str] = mapped_column(ForeignKey("sessions.id", ondelete="CASCADE"), index=True)
    position: Mapped[int] = mapped_column(Integer)
    level: Mapped[str] = mapped_column(String(128))
    attempt: Mapped[int] = mapped_column(Integer)
    tool: Mapped[str] = mapped_column(String(32))
    x: Mapped[float] = mapped_column(Float)
    y: Mapped[float] = mapped_column(Float)
    client_ms: Mapped[int | None] = mapped_column(Integer, nullable=True)
    client_legal: Mapped[bool] = mapped_column(Boolean)
    client_success: Mapped[bool | None] = mapped_column(Boolean, nullable=True)
    # The server's re-simulation with the same core; all three None while it is pending (it
    # runs off the request path, after the event is committed and acknowledged).
    server_legal: Mapped[bool | None] = mapped_column(Boolean, nullable=True)
    server_success: Mapped[bool | None] = mapped_column(Boolean, nullable=True)
    match: Mapped[bool | None] = mapped_column(Boolean, nullable=True)
    # So that a placement and its event are inserted in one flush, the event first.
    event: Mapped[Event] = relationship()


class Page(Base):
    """A page that opened a session (a load, a reload, a second tab, another device)."""

    __tablename__ = "pages"

    id: Mapped[int] = mapped_column(Integer, primary_key=True, autoincrement=True)
    session_id: Mapped[str] = mapped_column(ForeignKey("sessions.id", ondelete="CASCADE"), index=True)
    page: Mapped[str] = mapped_column(String(32), unique=True)
    opened_at: Mapped[float] = mapped_column(Float)
    resumed: Mapped[bool] = mapped_column(Boolean)


class Audit(Base):
    __tablename__ = "audit"

    id: Mapped[int] = mapped_column(Integer, primary_key=True, autoincrement=True)
    time: Mapped[float] = mapped_column(Float)
    action: Mapped[str] = mapped_column(String(64))
    detail: Mapped[str] = mapped_column(Text)


class Setting(Base):
    """Server settings kept with the data, e.g. the secret session tokens derive from (so
    that a restarted server accepts the sessions it started)."""

    __tablename__ = "settings"

    key: Mapped[str] = mapped_column(String(64), primary_key=True)
    value: Mapped[str] = mapped_column(Text)
