"""``vtools serve`` (the experiment server) and ``vtools export`` (its data as CSV)."""

from __future__ import annotations

import gc
import os
import secrets
from pathlib import Path
from typing import Annotated

import typer

DEFAULT_DB = "experiment.db"


def serve(
    experiment: Annotated[
        Path | None, typer.Option(help="Experiment config (YAML or JSON); default: the bundled suite")
    ] = None,
    db: Annotated[str, typer.Option(help="Database: a file path (SQLite) or postgresql://user@host/name")] = DEFAULT_DB,
    port: Annotated[int, typer.Option(help="Port to listen on")] = 8000,
    host: Annotated[str, typer.Option(help="Address to listen on")] = "127.0.0.1",
    admin_token: Annotated[str | None, typer.Option(envvar="VTOOLS_ADMIN_TOKEN", help="Token for /admin")] = None,
) -> None:
    """Serve the browser experiment: the game page at /, the admin at /admin."""
    from ..errors import DependencyNotInstalled

    try:
        import uvicorn

        from .experiment import load_experiment
        from .server import create_app
    except ImportError as e:
        raise DependencyNotInstalled(
            f"vtools serve needs the 'web' extra: pip install 'virtualtools[web]' ({e})"
        ) from e
    token = admin_token or secrets.token_urlsafe(18)
    from .resim import NICE

    app = create_app(load_experiment(experiment), db, admin_token=token, resim_nice=NICE)
    if not admin_token:
        typer.echo(f"admin: http://{host}:{port}/admin?token={token}")
    # What is loaded by now (modules, levels, the app) lives as long as the server: kept out
    # of the garbage collector's full collections, which otherwise walk all of it and stall
    # every request for a few hundred ms on a loaded machine.
    gc.collect()
    gc.freeze()
    uvicorn.run(app, host=host, port=port, log_level=os.environ.get("VTOOLS_LOG_LEVEL", "warning"))


def export_cmd(
    db: Annotated[str, typer.Option(help="Database: a file path (SQLite) or postgresql://...")],
    out: Annotated[Path, typer.Option(help="CSV of placements (published columns first)")],
    experiment: Annotated[Path | None, typer.Option(help="The experiment config the data came from")] = None,
) -> None:
    """Write the placements CSV, and events.csv and sessions.csv beside it."""
    from . import export
    from .experiment import load_experiment
    from .store import Store

    store = Store(db, load_experiment(experiment))
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(export.placements_csv(store))
        (out.parent / "events.csv").write_text(export.events_csv(store))
        (out.parent / "sessions.csv").write_text(export.sessions_csv(store))
    finally:
        store.close()
    typer.echo(f"wrote {out}, {out.parent / 'events.csv'}, {out.parent / 'sessions.csv'}")


def register(app: typer.Typer) -> None:
    app.command("serve")(serve)
    app.command("export")(export_cmd)
