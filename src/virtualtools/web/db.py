"""Opening the store's database: SQLite (WAL, full sync, writes serialised) or PostgreSQL by
URL, and the schema brought up to date with the migrations shipped in this package."""

from __future__ import annotations

from pathlib import Path

import sqlalchemy as sa
from sqlalchemy import event
from sqlalchemy.engine import Engine, make_url

from ..errors import VirtualToolsError

MIGRATIONS = Path(__file__).resolve().parent / "migrations"


class DatabaseError(VirtualToolsError):
    """The database URL is malformed, of an unsupported kind, or cannot be opened."""


def normalise_url(url: str) -> str:
    """A plain path means an SQLite file; ``postgresql://`` uses the psycopg (3) driver."""
    if "://" not in url:
        return f"sqlite:///{url}"
    if url.startswith("postgresql://") or url.startswith("postgres://"):
        return "postgresql+psycopg://" + url.split("://", 1)[1]
    return url


def _sqlite_pragmas(dbapi_conn, _record) -> None:
    # The driver's own transaction handling is off so that BEGIN IMMEDIATE below takes the
    # write lock at the start of each transaction: concurrent writers queue on busy_timeout
    # instead of failing half-way.
    dbapi_conn.isolation_level = None
    cur = dbapi_conn.cursor()
    cur.execute("PRAGMA journal_mode=WAL")
    # FULL: a committed (acknowledged) event survives the process being killed and the OS crashing.
    cur.execute("PRAGMA synchronous=FULL")
    cur.execute("PRAGMA foreign_keys=ON")
    cur.execute("PRAGMA busy_timeout=30000")
    cur.close()


def _sqlite_begin(conn) -> None:
    conn.exec_driver_sql("BEGIN IMMEDIATE")


def open_engine(url: str) -> Engine:
    """An engine for ``url`` (see :func:`normalise_url`) with the schema migrated to the head."""
    full = normalise_url(url)
    try:
        parsed = make_url(full)
    except sa.exc.ArgumentError as e:
        raise DatabaseError(f"database URL {url!r} is malformed: {e}") from e
    backend = parsed.get_backend_name()
    if backend == "sqlite":
        if parsed.database and parsed.database != ":memory:":
            Path(parsed.database).parent.mkdir(parents=True, exist_ok=True)
        engine = sa.create_engine(full, connect_args={"check_same_thread": False, "timeout": 30})
        event.listen(engine, "connect", _sqlite_pragmas)
        event.listen(engine, "begin", _sqlite_begin)
    elif backend == "postgresql":
        engine = sa.create_engine(full, pool_pre_ping=True, pool_size=10, max_overflow=20)
    else:
        raise DatabaseError(f"database URL {url!r}: unsupported back end {backend!r}; use sqlite or postgresql")
    try:
        migrate(engine)
    except sa.exc.OperationalError as e:
        engine.dispose()
        raise DatabaseError(f"cannot open the database {parsed.render_as_string(hide_password=True)}: {e.orig}") from e
    return engine


def migrate(engine: Engine) -> None:
    """Apply every migration the schema lacks (Alembic, run in-process)."""
    from alembic import command
    from alembic.config import Config

    cfg = Config()
    cfg.set_main_option("script_location", str(MIGRATIONS))
    with engine.begin() as conn:
        cfg.attributes["connection"] = conn
        command.upgrade(cfg, "head")
