"""What clients send, checked with pydantic: types, ranges, sizes, no unknown fields."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, StringConstraints, ValidationError, field_validator

from .errors import Invalid

Ident = Annotated[str, StringConstraints(min_length=1, max_length=128, pattern=r"^[A-Za-z0-9_.:@-]+$")]
Name = Annotated[str, StringConstraints(min_length=1, max_length=128)]

# Events that only describe the participant's situation: accepted in any stage, even after the end.
CONTEXT_TYPES = ("context", "focus", "blur", "visibility", "heartbeat", "resize")
FLOW_TYPES = ("consent", "instructions_done", "placement", "illegal_click", "reset", "success_seen", "advance")
END_TYPES = ("debrief_done", "withdraw")
EVENT_TYPES = CONTEXT_TYPES + FLOW_TYPES + END_TYPES
MAX_PAYLOAD = 8192  # bytes of JSON: far more than any event needs


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)


class StartRequest(Strict):
    PROLIFIC_PID: Ident
    STUDY_ID: Ident
    SESSION_ID: Ident


PageId = Annotated[str, StringConstraints(min_length=1, max_length=32, pattern=r"^[A-Za-z0-9_-]+$")]


class EventIn(Strict):
    seq: int = Field(ge=0, le=10_000_000)
    type: Literal[EVENT_TYPES]  # type: ignore[valid-type]
    client_ms: int | None = Field(default=None, ge=0, le=86_400_000)
    payload: dict[str, Any] = Field(default_factory=dict)
    # The page that made it (from /api/session); events of an older page are kept and flagged.
    page: PageId | None = None

    @field_validator("payload")
    @classmethod
    def _small(cls, v: dict[str, Any]) -> dict[str, Any]:
        import json

        if len(json.dumps(v)) > MAX_PAYLOAD:
            raise ValueError(f"payload is larger than {MAX_PAYLOAD} bytes of JSON")
        return v


class Consent(Strict):
    agree: bool
    version: Name


class Placement(Strict):
    level: Name
    tool: Annotated[str, StringConstraints(min_length=1, max_length=32)]
    x: float = Field(ge=-10_000, le=10_000, allow_inf_nan=False)
    y: float = Field(ge=-10_000, le=10_000, allow_inf_nan=False)
    legal: bool
    success: bool | None = None


class LevelRef(Strict):
    level: Name


class CompleteRequest(Strict):
    next_seq: int = Field(ge=0)
    # The page asking, and how many events and placements (legal or not) it made: the code is
    # given only when the server holds every one of them.
    page: PageId | None = None
    events: int | None = Field(default=None, ge=0)
    placements: int | None = Field(default=None, ge=0)


PAYLOADS: dict[str, type[BaseModel]] = {
    "consent": Consent,
    "placement": Placement,
    "illegal_click": Placement,
    "reset": LevelRef,
    "success_seen": LevelRef,
    "advance": LevelRef,
}


def describe(e: ValidationError, prefix: str = "") -> str:
    """pydantic's errors as one line: field path, what is wrong."""
    parts = []
    for err in e.errors()[:5]:
        loc = ".".join(str(p) for p in err["loc"])
        parts.append(f"{prefix}{loc}: {err['msg']}")
    return "; ".join(parts)


def parse(model: type[BaseModel], data: Any, prefix: str = "") -> Any:
    """``model`` validated from ``data``, or :class:`Invalid` naming the fields."""
    try:
        return model.model_validate(data)
    except ValidationError as e:
        raise Invalid(describe(e, prefix)) from e
