"""The level editor's server (``vtools edit``): the editor page, the levels of one folder, the
validator, saving, and the long checks (the guessing grid, SSUP's solvability) as jobs.

The page draws, edits and tries levels with the same core as the game (``/vtcore.js``); the
server holds the one validator (the world's, what ``vtools check`` runs first) and the folder.
Every request is validated: a bad one is answered with a 4xx naming what is wrong (a
:class:`LevelError` becomes 422 with its field and the object it concerns), never a raw
exception. Levels are files ``NAME.json`` directly in the folder; a name is checked before it
becomes a path, so nothing is read or written outside it.

The long checks belong to the layers above ``web/`` (``levels/`` computes the grid, ``agents/``
plays SSUP): the command that starts the editor passes them in as :class:`EditorChecks`.
"""

from __future__ import annotations

import hashlib
import os
import re
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, JSONResponse, PlainTextResponse, Response
from fastapi.staticfiles import StaticFiles
from pydantic import BaseModel, ConfigDict, Field

from ..errors import LevelError, VirtualToolsError
from ..world.bridge import bundle_path
from ..world.level import Level, level_from_text
from .editor_jobs import Jobs, Progress
from .errors import Conflict, Invalid, NotFound, WebError, invalid_request
from .server import STATIC, BodyLimit

MAX_LEVEL_BYTES = 1024 * 1024  # the bundled levels are under 20 KiB; the published ones under 10 KiB
NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,99}")
DEFAULT_PORT = 8010

# A long check: (level, its parameters, progress) -> a JSON-able result.
Check = Callable[[Level, dict[str, Any], Progress], dict[str, Any]]


@dataclass(frozen=True)
class EditorChecks:
    """The checks the editor runs on the server, given by the command that starts it:
    ``review`` is ``vtools check`` (findings, no-action outcome, guessing grid and its points
    for the heat map); ``solvability`` plays SSUP a few runs. ``None``: not offered."""

    review: Check | None = None
    solvability: Check | None = None


class LevelText(BaseModel):
    """A level as the page holds it: its JSON text, exactly."""

    model_config = ConfigDict(extra="forbid")
    text: str = Field(max_length=MAX_LEVEL_BYTES)


class SaveRequest(LevelText):
    """Save ``text`` as the folder's ``NAME.json``; ``overwrite`` must be true to replace a file."""

    overwrite: bool = False


class CheckRequest(LevelText):
    """Start a long check: ``step`` is the guessing grid's spacing (px), ``runs`` SSUP's runs."""

    step: int = Field(default=20, ge=10, le=300)
    runs: int = Field(default=5, ge=1, le=20)


def level_path(folder: Path, name: str) -> Path:
    """The file of level ``name`` (with or without ``.json``) in ``folder``; refuses a name that
    is not a plain file name (no separators, no ``..``, no leading dot) or that resolves outside."""
    stem = name[:-5] if name.endswith(".json") else name
    if not NAME.fullmatch(stem) or ".." in stem:
        raise Invalid(
            f"level name {name!r}: expected letters, digits, '_', '-' or '.' (at most 100, no '..'), e.g. Ledge_B"
        )
    path = (folder / f"{stem}.json").resolve()
    if path.parent != folder.resolve():
        raise Invalid(f"level name {name!r} is outside the level folder")
    return path


def parse_level(text: str, name: str | None = None) -> Level:
    """The level ``text`` describes, through the world's validator; a refusal is :class:`Invalid`
    with the validator's ``field`` and the ``object`` (or block, or tool) it concerns."""
    try:
        return level_from_text(text, name=name)
    except LevelError as e:
        raise Invalid(str(e), field=e.field, object=concerned(e.field)) from None


def concerned(field: str | None) -> str | None:
    """The object, block or tool a validator's field path is about (``world.objects.Ball.radius``
    -> ``Ball``), or None."""
    if not field:
        return None
    parts = field.split(".")
    if parts[:2] in (["world", "objects"], ["world", "blocks"]) and len(parts) > 2:
        return parts[2]
    if parts[0] == "tools" and len(parts) > 1:
        return parts[1]
    return None


def level_files(folder: Path) -> list[str]:
    """The names of the level files directly in ``folder`` (what an experiment reads from it)."""
    return sorted(p.stem for p in folder.glob("*.json") if p.is_file() and NAME.fullmatch(p.stem))


def write_level(path: Path, text: str) -> None:
    """Write ``text`` (UTF-8, newlines as given) to ``path`` atomically: a failed save leaves
    the old file as it was."""
    fd, tmp = tempfile.mkstemp(prefix=".editor-", suffix=".json", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def create_editor_app(folder: str | Path, *, checks: EditorChecks | None = None, start: str | None = None) -> FastAPI:
    """The editor's app on the level folder ``folder`` (which must exist); ``start`` is the
    level the page opens first."""
    root = Path(folder).resolve()
    if not root.is_dir():
        raise NotFound(f"level folder {folder} does not exist")
    if start is not None:
        level_path(root, start)
    checks = checks or EditorChecks()
    jobs = Jobs()
    app = FastAPI(title="virtualtools level editor", version="1", docs_url=None, redoc_url=None)
    app.add_middleware(BodyLimit, limit=2 * MAX_LEVEL_BYTES)
    app.router.add_event_handler("shutdown", jobs.close)

    @app.exception_handler(WebError)
    async def _web_error(_req: Request, e: WebError):
        return JSONResponse({"detail": str(e), **e.extra}, status_code=e.status)

    @app.exception_handler(VirtualToolsError)
    async def _refused(_req: Request, e: VirtualToolsError):
        return JSONResponse({"detail": str(e)}, status_code=400)

    app.add_exception_handler(RequestValidationError, invalid_request)

    @app.get("/", include_in_schema=False)
    def index():
        return FileResponse(STATIC / "editor" / "index.html", headers={"Cache-Control": "no-store"})

    @app.get("/favicon.ico", include_in_schema=False)
    def favicon():
        return Response(status_code=204)

    @app.get("/vtcore.js", include_in_schema=False)
    def core():
        return FileResponse(bundle_path(), media_type="text/javascript")

    app.mount("/static", StaticFiles(directory=STATIC), name="static")

    @app.get("/api/folder")
    def folder_info() -> dict[str, Any]:
        """The folder's levels, the level to open first and which long checks are offered."""
        return {
            "folder": str(folder),  # as the user gave it: the page shows what they typed
            "levels": level_files(root),
            "start": Path(start).stem if start else None,
            "checks": {"review": checks.review is not None, "solvability": checks.solvability is not None},
        }

    @app.get("/api/levels/{name}")
    def read(name: str) -> dict[str, Any]:
        """A level's text, exactly as in its file."""
        path = level_path(root, name)
        if not path.is_file():
            raise NotFound(f"no level {path.stem!r} in the folder; it has {level_files(root)}")
        try:
            text = path.read_bytes().decode("utf-8")
        except UnicodeDecodeError:
            raise Invalid(f"{path.name} is not UTF-8 text; the editor opens UTF-8 level files") from None
        return {"name": path.stem, "text": text}

    @app.post("/api/validate")
    def validate(req: LevelText) -> dict[str, Any]:
        """The validator's verdict: 200 with the level's summary, or 422 naming the field."""
        level = parse_level(req.text)
        return {
            "valid": True,
            "objects": len(level.objects),
            "goal": level.gcond.type if level.gcond else None,
            "content_hash": level.content_hash(),
        }

    @app.put("/api/levels/{name}")
    def save(name: str, req: SaveRequest) -> dict[str, Any]:
        """Write a valid level's text to ``NAME.json`` in the folder, byte for byte."""
        path = level_path(root, name)
        parse_level(req.text, path.stem)
        if path.exists() and not req.overwrite:
            raise Conflict(f"{path.name} exists already; save with overwrite to replace it")
        write_level(path, req.text)
        data = req.text.encode("utf-8")
        return {"name": path.stem, "bytes": len(data), "sha256": hashlib.sha256(data).hexdigest()}

    def start_job(kind: str, req: CheckRequest) -> dict[str, Any]:
        run = getattr(checks, kind)
        if run is None:
            raise NotFound(f"this editor was started without the {kind} check")
        level = parse_level(req.text, "edited")
        params = {"step": req.step, "runs": req.runs}
        return {"job": jobs.submit(kind, lambda progress: run(level, params, progress))}

    @app.post("/api/review")
    def review(req: CheckRequest) -> dict[str, Any]:
        """Start ``vtools check`` on the level (findings, guessing grid); poll ``/api/jobs/ID``."""
        return start_job("review", req)

    @app.post("/api/solvability")
    def solvability(req: CheckRequest) -> dict[str, Any]:
        """Start SSUP's runs on the level; poll ``/api/jobs/ID``."""
        return start_job("solvability", req)

    @app.get("/api/jobs/{job_id}")
    def job(job_id: str) -> dict[str, Any]:
        """A job's progress (``done`` of ``total``), then its ``result`` or ``error``."""
        return jobs.status(job_id)

    @app.get("/healthz", include_in_schema=False)
    def health():
        return PlainTextResponse("ok")

    return app
