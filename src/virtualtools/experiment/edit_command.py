"""``vtools edit``: the level editor in the browser, on a folder of levels (a study's level
folder), with ``vtools check`` and SSUP's solvability offered from the server."""

from __future__ import annotations

import webbrowser
from pathlib import Path
from typing import Annotated

import typer

from ..cli_support import CliError, in_range, listening_socket


def edit(
    level: Annotated[
        Path | None, typer.Argument(help="a level JSON file to open (its folder is the level folder)")
    ] = None,
    folder: Annotated[
        Path | None, typer.Option(help="the level folder to open and save in (default: LEVEL's folder, or .)")
    ] = None,
    port: Annotated[int, typer.Option(callback=in_range(1, 65535), help="port to listen on")] = 8010,
    host: Annotated[str, typer.Option(help="address to listen on")] = "127.0.0.1",
    open_browser: Annotated[bool, typer.Option("--open/--no-open", help="open the page in a browser")] = True,
) -> None:
    """Open the level editor: draw a level as the game draws it, try placements on the game's
    core, validate and check it, and save it into the level folder (never outside it)."""
    from ..errors import DependencyNotInstalled  # noqa: PLC0415

    try:
        import uvicorn  # noqa: PLC0415

        from ..web.editor import create_editor_app  # noqa: PLC0415
        from .editor_checks import editor_checks  # noqa: PLC0415
    except ImportError as e:
        raise DependencyNotInstalled(f"vtools edit needs the 'web' extra: pip install 'virtualtools[web]' ({e})") from e
    if level is not None and not level.is_file():
        raise CliError(f"{level}: no such level file")
    if level is not None and level.suffix != ".json":
        raise CliError(f"{level}: not a .json level file")
    root = folder or (level.parent if level is not None else Path("."))
    if not root.is_dir():
        raise CliError(f"{root}: no such folder")
    if level is not None and level.resolve().parent != root.resolve():
        raise CliError(f"{level} is not in the level folder {root}; give --folder its folder, or leave it out")
    sock = listening_socket(host, port)
    try:
        app = create_editor_app(root, checks=editor_checks(), start=level.name if level else None)
    except BaseException:
        sock.close()
        raise
    url = f"http://{host if ':' not in host else f'[{host}]'}:{port}/"
    typer.echo(f"level editor on {root.resolve()}: {url}")
    if open_browser:
        webbrowser.open(url)
    uvicorn.Server(uvicorn.Config(app, log_level="warning", access_log=False)).run(sockets=[sock])


def register(app: typer.Typer) -> None:
    app.command("edit")(edit)
