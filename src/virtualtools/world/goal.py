"""The goal condition of a level (ORIGINAL-SEMANTICS §2.3, §6) and the placed tool's name."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, ClassVar

from ..errors import LevelError
from .fields import Ctx, Field, bounded, emit_number, emit_record, mapping, name_list, parse_fields, required, text
from .frozen import freeze, thaw
from .limits import MAX_DURATION

GOAL_TYPES = ("SpecificInGoal", "ManyInGoal", "AnyInGoal", "SpecificTouch", "AnyTouch")
PLACED = "PLACED"  # the placed tool's name in the world: a valid goal target, never an object's name


def _goal_type(v: Any, ctx: Ctx) -> str:
    if v not in GOAL_TYPES:
        raise ctx.error(f"unknown goal condition {v!r}; expected one of {list(GOAL_TYPES)}")
    return v


@dataclass(frozen=True)
class GoalCondition:
    """What counts as success (§6): ``type`` is one of :data:`GOAL_TYPES`; ``duration`` is in
    world seconds. ``obj`` is the target of the Specific types, ``objlist`` the targets of
    ManyInGoal, ``exclusions`` the objects AnyInGoal ignores; a target may be :data:`PLACED`."""

    type: str
    goal: str
    duration: float = 0.0
    obj: str | None = None
    objlist: tuple[str, ...] | None = None
    exclusions: tuple[str, ...] | None = None
    raw: dict[str, Any] | None = field(default=None, repr=False, compare=False)

    FIELDS: ClassVar[list[Field]] = [
        Field("type", "type", _goal_type, lambda v: v),
        Field("goal", "goal", text, lambda v: v),
        Field("obj", "obj", text, lambda v: v, optional=True),
        Field("objlist", "objlist", name_list, list, optional=True),
        Field("exclusions", "exclusions", name_list, list, optional=True),
        Field("duration", "duration", lambda v, c: bounded(v, c, 0, MAX_DURATION, "a duration (s)"), emit_number),
    ]

    def __post_init__(self) -> None:
        parse_fields(self, self.FIELDS)
        object.__setattr__(self, "raw", None if self.raw is None else freeze(self.raw))
        if self.type in ("SpecificInGoal", "SpecificTouch") and self.obj is None:
            raise LevelError(f"{self.type} needs the name of its target object", field="obj")
        if self.type == "ManyInGoal" and not self.objlist:
            raise LevelError("ManyInGoal needs a non-empty list of object names", field="objlist")

    @property
    def targets(self) -> tuple[str, ...]:
        """The objects whose distance to the goal the reward measures."""
        if self.type == "ManyInGoal":
            return tuple(self.objlist or ())
        if self.type in ("SpecificInGoal", "SpecificTouch"):
            return (self.obj,) if self.obj else ()
        return ()

    def references(self) -> list[tuple[str, str]]:
        """(field path, name) of every object name this goal type reads, besides ``goal``."""
        if self.type in ("SpecificInGoal", "SpecificTouch"):
            return [("obj", self.obj or "")]
        if self.type == "ManyInGoal":
            return [(f"objlist.{i}", n) for i, n in enumerate(self.objlist or ())]
        if self.type == "AnyInGoal":
            return [(f"exclusions.{i}", n) for i, n in enumerate(self.exclusions or ())]
        return []

    def replace(self, **changes: Any) -> GoalCondition:
        """A copy with ``changes`` applied (and checked)."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        return thaw(emit_record(self, self.FIELDS, self.raw, {}))

    def engine_record(self) -> dict[str, Any]:
        out: dict[str, Any] = {"type": self.type, "goal": self.goal, "duration": self.duration}
        for key in ("obj", "objlist", "exclusions"):
            if getattr(self, key) is not None:
                out[key] = thaw(getattr(self, key))
        return out

    @classmethod
    def parse(cls, d: Any, ctx: Ctx) -> GoalCondition:
        d = mapping(d, ctx)
        required(d, "type", ctx)
        required(d, "goal", ctx)
        try:
            return cls(
                type=d["type"],
                goal=d["goal"],
                duration=d.get("duration", 0),
                obj=d.get("obj"),
                objlist=d.get("objlist"),
                exclusions=d.get("exclusions"),
                raw=d,
            )
        except LevelError as e:
            raise ctx.relocate(e) from None
