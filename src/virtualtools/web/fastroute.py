"""The busiest route, ``POST /api/session/{id}/events``, served without FastAPI's per-request
machinery (dependency solving, parameter extraction: ~0.5 ms of CPU a request, more than
storing the event on the hot path).

An ASGI middleware: a well-formed request (``Content-Type: application/json``, a body that is
JSON and a valid :class:`EventIn`, validated by the same pydantic model) is stored here, and
its acknowledgement or refusal is answered as the FastAPI route would. Every other request --
malformed, of another content type, or not this route -- goes on to FastAPI with its body
replayed, so what a bad request gets back is FastAPI's answer, unchanged. The route stays
declared in FastAPI (the OpenAPI schema lists it) and answers whatever falls through.
"""

from __future__ import annotations

import json
import re

from pydantic import ValidationError

from .errors import WebError
from .schemas import EventIn

_PATH = re.compile(r"^/api/session/([^/]+)/events$")


class FastEvents:
    """ASGI middleware serving well-formed event posts with ``store.append_async``."""

    def __init__(self, app, store):
        self.app = app
        self.store = store

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http" or scope["method"] != "POST" or (m := _PATH.match(scope["path"])) is None:
            return await self.app(scope, receive, send)
        content_type = token = None
        for k, v in scope["headers"]:
            if k == b"content-type" and content_type is None:
                content_type = v
            elif k == b"x-session-token" and token is None:
                token = v.decode("latin-1")
        messages = []
        body = b""
        while True:
            msg = await receive()
            messages.append(msg)
            if msg["type"] != "http.request":
                break
            body += msg.get("body", b"")
            if not msg.get("more_body", False):
                break
        ev = None
        if content_type is not None and content_type.split(b";", 1)[0].strip().lower() == b"application/json":
            try:
                ev = EventIn.model_validate(json.loads(body))
            except (ValueError, ValidationError, RecursionError, TypeError):
                ev = None
        if ev is None or messages[-1]["type"] != "http.request":
            return await self.app(scope, _replay(messages, receive), send)
        try:
            status, out = 200, await self.store.append_async(m.group(1), token, ev)
        except WebError as e:
            status, out = e.status, {"detail": str(e), **e.extra}
        # As starlette's JSONResponse renders it.
        data = json.dumps(out, ensure_ascii=False, allow_nan=False, indent=None, separators=(",", ":")).encode()
        headers = [(b"content-length", str(len(data)).encode()), (b"content-type", b"application/json")]
        await send({"type": "http.response.start", "status": status, "headers": headers})
        await send({"type": "http.response.body", "body": data})


def _replay(messages, receive):
    """A ``receive`` that gives the messages already read, then the connection's own."""
    pending = list(messages)

    async def replayed():
        if pending:
            return pending.pop(0)
        return await receive()

    return replayed
