"""The experiment server: the game page, the participant API, the admin and the exports.

Every refusal is a 4xx with a message naming what is wrong; request bodies are limited in size;
the admin routes need the admin token (``Authorization: Bearer TOKEN`` or ``?token=TOKEN``).
"""

from __future__ import annotations

import html
import json
import secrets
from contextlib import asynccontextmanager
from pathlib import Path
from typing import Any

from fastapi import FastAPI, Header, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, HTMLResponse, JSONResponse, PlainTextResponse, Response
from fastapi.staticfiles import StaticFiles

from ..world.bridge import bundle_path
from . import export
from .errors import Forbidden, NotFound, WebError, invalid_request
from .experiment import Experiment
from .fastroute import FastEvents
from .schemas import CompleteRequest, EventIn, StartRequest, describe
from .store import Store

STATIC = Path(__file__).resolve().parent / "static"
MAX_BODY = 64 * 1024  # bytes; an event is well under 10 KiB
# `vtools edit` on its default port: the level editor runs beside the study, on its level folder.
EDITOR_URL = "http://127.0.0.1:8010/"


class BodyLimit:
    """ASGI middleware: a request whose body exceeds ``limit`` bytes gets 413, unread."""

    def __init__(self, app, limit: int = MAX_BODY):
        self.app = app
        self.limit = limit

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        for k, v in scope.get("headers", []):
            if k == b"content-length" and (not v.isdigit() or int(v) > self.limit):
                return await self._refuse(send)
        seen = 0

        async def limited():
            nonlocal seen
            msg = await receive()
            if msg["type"] == "http.request":
                seen += len(msg.get("body", b""))
                if seen > self.limit:
                    raise _TooLarge
            return msg

        try:
            await self.app(scope, limited, send)
        except _TooLarge:
            await self._refuse(send)

    async def _refuse(self, send):
        body = json.dumps({"detail": f"request body larger than {self.limit} bytes"}).encode()
        await send({"type": "http.response.start", "status": 413, "headers": [(b"content-type", b"application/json")]})
        await send({"type": "http.response.body", "body": body})


class _TooLarge(Exception):
    pass


def create_app(
    experiment: Experiment,
    db_url: str,
    *,
    admin_token: str,
    seed: int | None = None,
    resim_nice: int = 0,
    editor_url: str = EDITOR_URL,
) -> FastAPI:
    """The server's app on a store at ``db_url`` (migrated on start). ``resim_nice``: lower
    the CPU priority of the re-simulations' node worker by this much (``vtools serve``: 10).
    ``editor_url``: where the admin page's link to the level editor (``vtools edit``) points."""
    store = Store(db_url, experiment, seed=seed)

    @asynccontextmanager
    async def lifespan(_app):
        # Re-simulates placements off the request path, beginning with any a killed server
        # left pending.
        store.resim.start(nice=resim_nice)
        yield
        store.close()

    app = FastAPI(title="virtualtools experiment", version="1", docs_url=None, redoc_url=None, lifespan=lifespan)
    app.state.store = store
    # Added first, so BodyLimit runs before it (outside it).
    app.add_middleware(FastEvents, store=store)
    app.add_middleware(BodyLimit)

    @app.exception_handler(WebError)
    async def _web_error(_req: Request, e: WebError):
        return JSONResponse({"detail": str(e), **e.extra}, status_code=e.status)

    app.add_exception_handler(RequestValidationError, invalid_request)

    # -- the page -----------------------------------------------------------------------------

    @app.get("/", include_in_schema=False)
    def index():
        return FileResponse(STATIC / "index.html", headers={"Cache-Control": "no-store"})

    @app.get("/favicon.ico", include_in_schema=False)
    def favicon():
        return Response(status_code=204)

    @app.get("/vtcore.js", include_in_schema=False)
    def core():
        return FileResponse(bundle_path(), media_type="text/javascript")

    if STATIC.is_dir():
        app.mount("/static", StaticFiles(directory=STATIC), name="static")
        # The jsPsych plugin, its example timeline and (after make setup) jsPsych itself.
        app.mount("/jspsych", StaticFiles(directory=STATIC / "jspsych", html=True), name="jspsych")

    # -- the participant's API ----------------------------------------------------------------

    @app.post("/api/session")
    async def start(req: StartRequest):
        """Start the session of (STUDY_ID, PROLIFIC_PID), or resume it."""
        return JSONResponse(await store.start_async(req))

    @app.get("/api/session/{session_id}/state")
    def state(session_id: str, x_session_token: str | None = Header(default=None)) -> dict[str, Any]:
        """The session's current stage, level and clock."""
        return store.state(session_id, x_session_token)

    @app.post("/api/session/{session_id}/events")
    async def events(session_id: str, ev: EventIn, x_session_token: str | None = Header(default=None)):
        """Store one event; the acknowledgement comes after the commit (a placement's server
        outcome is re-simulated after it: ``server_outcome: pending``). Well-formed requests
        are answered by fastroute.FastEvents before they get here, the same way."""
        # A JSONResponse as is: the busiest route skips the response model's encoding.
        return JSONResponse(await store.append_async(session_id, x_session_token, ev))

    @app.post("/api/session/{session_id}/complete")
    def complete(session_id: str, req: CompleteRequest, x_session_token: str | None = Header(default=None)):
        """The completion code, once the session has ended and every event and placement the
        page made is stored (counted by page when it names itself)."""
        return store.complete(
            session_id, x_session_token, req.next_seq, page=req.page, events=req.events, placements=req.placements
        )

    @app.get("/api/session/{session_id}/page")
    def page(session_id: str, x_session_token: str | None = Header(default=None)) -> dict[str, Any]:
        """Which page plays the session now: a page that is not stops taking input."""
        return store.page(session_id, x_session_token)

    @app.get("/api/levels/{name}")
    def level(name: str) -> dict[str, Any]:
        """A level of this experiment, in the level format (for the replay viewer)."""
        if name not in experiment.levels:
            raise NotFound(f"unknown level {name!r}; this experiment has {sorted(experiment.levels)}")
        return json.loads(experiment.levels[name].level.to_json())

    @app.get("/api/design")
    def design() -> dict[str, Any]:
        """The experiment's levels and design, for front ends that run the procedure
        themselves (the jsPsych example timeline)."""
        cfg = experiment.config
        pairs = {n: e.pair for n, e in experiment.levels.items() if e.pair and e.pair in experiment.levels}
        return {
            "name": experiment.name,
            "design": cfg["design"],
            "playground": {
                "level": Path(cfg["playground"]["level"]).stem,
                **{k: cfg["playground"][k] for k in ("min_seconds", "min_placements")},
            },
            "practice": {
                "levels": [Path(p).stem for p in cfg["practice"]["levels"]],
                "time_limit_s": cfg["practice"]["time_limit_s"],
            },
            "main": list(experiment.main),
            "pairs": pairs,
            "time_limit_s": cfg["time_limit_s"],
            "texts": cfg["texts"],
        }

    @app.get("/replay", include_in_schema=False)
    def replay():
        return FileResponse(STATIC / "replay.html", headers={"Cache-Control": "no-store"})

    # -- admin --------------------------------------------------------------------------------

    def check(request: Request) -> None:
        auth = request.headers.get("authorization", "")
        given = auth[7:] if auth.lower().startswith("bearer ") else request.query_params.get("token", "")
        if not given or not secrets.compare_digest(given, admin_token):
            raise Forbidden("the admin routes need the admin token (Authorization: Bearer TOKEN or ?token=TOKEN)")

    def csv_response(text: str, name: str) -> Response:
        return Response(text, media_type="text/csv", headers={"Content-Disposition": f'attachment; filename="{name}"'})

    ids_shown = experiment.config["data_protection"]["prolific_ids"] == "admin"

    @app.get("/admin", response_class=HTMLResponse)
    def admin(request: Request):
        """Participants, their status and progress (refreshes itself every 15 s)."""
        check(request)
        rows = export.session_rows(store, mapping=ids_shown)
        backlog = store.resim.status()["pending"]
        tok = html.escape(request.query_params.get("token", ""))
        pid_head = "<th>Prolific ID</th>" if ids_shown else ""
        cells = "".join(
            f"<tr><td><a href='/admin/participant/{html.escape(r['pseudonym'])}?token={tok}'>"
            f"{html.escape(r['pseudonym'])}</a></td>"
            + (f"<td>{html.escape(r['prolific_pid'])}</td>" if ids_shown else "")
            + f"<td>{html.escape(r['study_id'])}</td><td>{html.escape(r['status'])}</td>"
            f"<td>{r['stage_index']}/{r['stages']}</td><td>{r['next_seq']}</td><td>{r['pages']}</td>"
            f"<td>{html.escape(r['completion_code'])}</td></tr>"
            for r in rows
        )
        names = ("export", "events", "sessions", "audit") + (("participants",) if ids_shown else ())
        links = " · ".join(f'<a href="/admin/{n}.csv?token={tok}">{n}.csv</a>' for n in names)
        links += f' · <a href="/replay?token={tok}">replay</a> · <a href="/admin?token={tok}">refresh</a>'
        links += (
            f' · <a href="{html.escape(editor_url)}" title="vtools edit --folder LEVELS (the study\'s level folder)">'
            "level editor</a>"
        )
        return (
            "<!doctype html><meta charset=utf-8><meta http-equiv=refresh content=15><title>Admin</title>"
            "<style>body{font-family:sans-serif;margin:1.5em}table{border-collapse:collapse}"
            "td,th{border:1px solid #bbb;padding:3px 8px}</style><h1>Participants</h1>"
            f"<p>{len(rows)} sessions · {backlog} placements awaiting re-simulation · {links}</p>"
            f"<table><tr><th>participant</th>{pid_head}<th>study</th><th>status</th><th>stage</th>"
            f"<th>events</th><th>pages</th><th>code</th></tr>{cells}</table>"
        )

    def _participant(pseudonym: str) -> dict[str, Any]:
        row = next((r for r in export.session_rows(store, mapping=True) if r["pseudonym"] == pseudonym), None)
        if row is None:
            raise NotFound(f"no participant {pseudonym!r}")
        return row

    @app.get("/admin/participant/{pseudonym}", response_class=HTMLResponse)
    def participant_page(pseudonym: str, request: Request):
        """One participant: their session, level by level, and their data to download."""
        check(request)
        r = _participant(pseudonym)
        tok = html.escape(request.query_params.get("token", ""))
        who = html.escape(pseudonym)
        levels = export.level_rows(store, pseudonym)
        head = "".join(
            f"<th>{c}</th>" for c in ("#", "stage", "level", "variant", "s", "attempts", "solved", "hidden ms")
        )
        cells = "".join(
            "<tr>"
            + "".join(
                f"<td>{html.escape(str(v[k]))}</td>"
                for k in ("position", "stage", "level", "variant", "seconds", "attempts", "solved", "hidden_ms")
            )
            + "</tr>"
            for v in levels
        )
        pid = f"<p>Prolific ID: {html.escape(r['prolific_pid'])}</p>" if ids_shown else ""
        downloads = " · ".join(
            f"<a href='/admin/participant/{who}/{n}.csv?token={tok}'>{n}.csv</a>" for n in ("placements", "events")
        )
        return (
            f"<!doctype html><meta charset=utf-8><meta http-equiv=refresh content=15><title>{who}</title>"
            "<style>body{font-family:sans-serif;margin:1.5em}table{border-collapse:collapse}"
            "td,th{border:1px solid #bbb;padding:3px 8px}</style>"
            f"<p><a href='/admin?token={tok}'>all participants</a> · <a href='?token={tok}'>refresh</a></p>"
            f"<h1>{who}</h1>{pid}<p>study {html.escape(r['study_id'])} · status {html.escape(r['status'])} · "
            f"stage {r['stage_index']}/{r['stages']} · {r['next_seq']} events · {r['pages']} page(s) opened · "
            f"code {html.escape(r['completion_code']) or '-'}</p><p>{downloads}</p>"
            f"<table><tr>{head}</tr>{cells}</table>"
        )

    @app.get("/admin/participant/{pseudonym}/{what}.csv")
    def participant_csv(pseudonym: str, what: str, request: Request):
        """One participant's placements or events, as in the whole study's exports."""
        check(request)
        _participant(pseudonym)
        if what == "placements":
            return csv_response(export.placements_csv(store, pseudonym), f"{pseudonym}-placements.csv")
        if what == "events":
            return csv_response(export.events_csv(store, pseudonym), f"{pseudonym}-events.csv")
        raise NotFound(f"no {what}.csv; a participant has placements.csv and events.csv")

    @app.get("/admin/participants.csv")
    def mapping_csv(request: Request):
        """Pseudonym -> Prolific ids (only where data_protection.prolific_ids is "admin")."""
        check(request)
        if not ids_shown:
            raise Forbidden("this study's data_protection.prolific_ids is 'none': the mapping is not shown")
        return csv_response(export.mapping_csv(store), "participants.csv")

    @app.delete("/admin/prolific/{prolific_pid}")
    def delete_by_prolific_id(
        prolific_pid: str, request: Request, study: str | None = None, reason: str = "participant's request"
    ):
        """Delete a participant's data by their Prolific ID (and study, where they took several)."""
        check(request)
        return store.delete_by_prolific_id(prolific_pid, study, reason)

    @app.get("/admin/participants")
    def participants(request: Request) -> list[dict[str, Any]]:
        check(request)
        return export.session_rows(store)

    @app.get("/admin/status")
    def status(request: Request) -> dict[str, Any]:
        """The re-simulation's backlog and the group commit's counts."""
        check(request)
        c = store.committer
        return {"resimulation": store.resim.status(), "commits": {"transactions": c.batches, "events": c.jobs}}

    @app.get("/admin/placements.json")
    def placements(request: Request) -> list[dict[str, Any]]:
        """Every recorded placement (all stages), for the replay viewer."""
        check(request)
        return export.placement_rows(store, stages=("playground", "practice", "main"))

    @app.get("/admin/export.csv")
    def export_csv(request: Request):
        """Placements in the published format, then extra columns."""
        check(request)
        return csv_response(export.placements_csv(store), "export.csv")

    @app.get("/admin/events.csv")
    def events_csv(request: Request):
        check(request)
        return csv_response(export.events_csv(store), "events.csv")

    @app.get("/admin/sessions.csv")
    def sessions_csv(request: Request):
        check(request)
        return csv_response(export.sessions_csv(store), "sessions.csv")

    @app.get("/admin/audit.csv")
    def audit_csv(request: Request):
        check(request)
        return csv_response(export.to_csv(export.audit_rows(store), ["time", "action", "detail"]), "audit.csv")

    @app.delete("/admin/participants/{pseudonym}")
    def delete(pseudonym: str, request: Request, reason: str = "participant's request"):
        """Delete one participant's data (an audit record is kept)."""
        check(request)
        return store.delete_participant(pseudonym, reason)

    @app.get("/healthz", include_in_schema=False)
    def health():
        return PlainTextResponse("ok")

    return app


__all__ = ["create_app", "describe"]
