"""The store's and server's refusals: each carries the HTTP status the server answers with."""

from __future__ import annotations

from typing import Any

from ..errors import VirtualToolsError


class WebError(VirtualToolsError):
    """A request the experiment refuses; ``status`` is the HTTP code, ``extra`` goes in the body."""

    status = 400

    def __init__(self, message: str, **extra: Any):
        super().__init__(message)
        self.extra = extra


class NotFound(WebError):
    status = 404


class Forbidden(WebError):
    status = 403


class Conflict(WebError):
    status = 409


class Invalid(WebError):
    status = 422


async def invalid_request(_request: Any, e: Any) -> Any:
    """FastAPI's RequestValidationError as one 422 line naming each bad field (at most five)."""
    from fastapi.responses import JSONResponse

    parts = []
    for err in e.errors()[:5]:
        loc = ".".join(str(p) for p in err["loc"] if p != "body")
        parts.append(f"{loc or 'body'}: {err['msg']}")
    return JSONResponse({"detail": "; ".join(parts)}, status_code=422)
