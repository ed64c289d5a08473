"""``vtools serve`` (the experiment server) and ``vtools export`` (its data as CSV)."""

from __future__ import annotations

import copy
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
    access_log: Annotated[bool, typer.Option("--access-log", help="Log every request on stderr")] = False,
) -> None:
    """Serve the browser experiment: the game page at /, the admin at /admin. Prints the design,
    a participant link and the admin link; a port in use (or any other start-up failure) is one
    line on stderr and exit 1."""
    from ..cli_support import listening_socket
    from ..errors import DependencyNotInstalled

    try:
        import uvicorn

        from .experiment import load_experiment
        from .server import create_app
    except ImportError as e:
        raise DependencyNotInstalled(
            f"vtools serve needs the 'web' extra: pip install 'virtualtools[web]' ({e})"
        ) from e
    # The socket first: a port in use is said before anything is printed or opened.
    sock = listening_socket(host, port)
    try:
        token = admin_token or secrets.token_urlsafe(18)
        from .resim import NICE

        exp = load_experiment(experiment)
        app = create_app(exp, db, admin_token=token, resim_nice=NICE)
    except BaseException:
        sock.close()
        raise
    base = f"http://{host if ':' not in host else f'[{host}]'}:{port}"
    typer.echo(f"experiment {exp.name}: {exp.design_summary()}")
    typer.echo(f"participant link: {base}/?PROLIFIC_PID=pilot1&STUDY_ID=pilot&SESSION_ID=s1&noredirect=1")
    if admin_token:
        typer.echo(f"admin: {base}/admin?token=... (the token given with --admin-token or VTOOLS_ADMIN_TOKEN)")
    else:
        typer.echo(f"admin: {base}/admin?token={token}")
    # What is loaded by now (modules, levels, the app) lives as long as the server: kept out
    # of the garbage collector's full collections, which otherwise walk all of it and stall
    # every request for a few hundred ms on a loaded machine.
    gc.collect()
    gc.freeze()
    level = os.environ.get("VTOOLS_LOG_LEVEL", "warning")
    log_config = copy.deepcopy(uvicorn.config.LOGGING_CONFIG)
    if access_log:
        log_config["loggers"]["uvicorn.access"]["level"] = "INFO"
    config = uvicorn.Config(app, log_level=level, access_log=access_log, log_config=log_config)
    uvicorn.Server(config).run(sockets=[sock])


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
