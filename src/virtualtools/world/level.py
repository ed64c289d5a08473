"""A level of the Tools game and its original JSON format (ORIGINAL-SEMANTICS §2).

``load_level`` reads a file into a :class:`Level`; ``Level.to_dict`` writes it back exactly
(unknown keys, numbers written as strings and key order are kept), so a level that is loaded
and saved unchanged is byte-identical to the file it came from.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import LevelError
from .fields import (
    Ctx,
    Edits,
    Field,
    Tracked,
    Vec,
    convex_clockwise,
    emit_number,
    emit_points,
    emit_record,
    mapping,
    number,
    required,
)
from .objects import Block, Container, Goal, WorldObject, parse_object

GOAL_TYPES = ("SpecificInGoal", "ManyInGoal", "AnyInGoal", "SpecificTouch", "AnyTouch")
PLACED = "PLACED"  # the name the placed tool has in the world, and a valid goal target


@dataclass(eq=True)
class GoalCondition(Tracked):
    """What counts as success (§6): ``type`` is one of :data:`GOAL_TYPES`; ``duration`` is in
    world seconds."""

    type: str
    goal: str
    duration: float = 0.0
    obj: str | None = None
    objlist: tuple[str, ...] | None = None
    exclusions: tuple[str, ...] | None = None
    raw: dict[str, Any] | None = field(default=None, repr=False, compare=False)

    FIELDS = [
        Field("type", "type", lambda v, c: v, lambda v: v),
        Field("goal", "goal", lambda v, c: v, lambda v: v),
        Field("obj", "obj", lambda v, c: v, lambda v: v, optional=True),
        Field("objlist", "objlist", lambda v, c: None if v is None else tuple(v), list, optional=True),
        Field("exclusions", "exclusions", lambda v, c: None if v is None else tuple(v), list, optional=True),
        Field("duration", "duration", lambda v, c: number(v, c), emit_number),
    ]

    @property
    def targets(self) -> tuple[str, ...]:
        """The objects whose distance to the goal the reward measures."""
        if self.type == "ManyInGoal":
            return tuple(self.objlist or ())
        if self.type in ("SpecificInGoal", "SpecificTouch"):
            return (self.obj,) if self.obj else ()
        return ()

    def to_dict(self) -> dict[str, Any]:
        return emit_record(self, self.FIELDS, self.raw, {})

    @classmethod
    def parse(cls, d: Any, ctx: Ctx) -> GoalCondition:
        d = mapping(d, ctx)
        kind = required(d, "type", ctx)
        if kind not in GOAL_TYPES:
            raise ctx.at("type").error(f"unknown goal condition {kind!r}; expected one of {list(GOAL_TYPES)}")
        names = {}
        for key in ("objlist", "exclusions"):
            v = d.get(key)
            if v is not None and (not isinstance(v, list) or not all(isinstance(s, str) for s in v)):
                raise ctx.at(key).error("expected a list of object names")
            names[key] = None if v is None else tuple(v)
        if kind in ("SpecificInGoal", "SpecificTouch") and not isinstance(d.get("obj"), str):
            raise ctx.at("obj").error(f"{kind} needs the name of its target object")
        if kind == "ManyInGoal" and not names["objlist"]:
            raise ctx.at("objlist").error("ManyInGoal needs a non-empty list of object names")
        return cls(
            type=kind,
            goal=str(required(d, "goal", ctx)),
            duration=number(d.get("duration", 0), ctx.at("duration")),
            obj=d.get("obj"),
            objlist=names["objlist"],
            exclusions=names["exclusions"],
            raw=d,
        )


@dataclass(eq=True)
class World(Tracked):
    """The scene settings of ``world``; ``bts`` is overridden by the runner (0.01), as in the
    original ToolPicker."""

    dims: Vec = (600.0, 600.0)
    bts: float = 0.01
    gravity: float = 200.0
    defaults: dict[str, Any] = field(
        default_factory=lambda: {
            "density": 1,
            "friction": 0.5,
            "elasticity": 0.5,
            "color": "black",
            "bk_color": "white",
        }
    )
    constraints: dict[str, Any] = field(default_factory=dict)
    raw: dict[str, Any] | None = field(default=None, repr=False, compare=False)


@dataclass(eq=True)
class Level(Tracked):
    """A level: objects in file order (order matters to the engine), blocks, the goal condition
    and the three tools (each a list of convex clockwise polygons relative to the placement
    point)."""

    objects: dict[str, WorldObject]
    tools: dict[str, tuple[tuple[Vec, ...], ...]]
    gcond: GoalCondition | None = None
    blocks: dict[str, Block] = field(default_factory=dict)
    world: World = field(default_factory=World)
    tool_names: list[str] | None = None
    suc_text: str | None = None
    extra: dict[str, Any] = field(default_factory=dict)
    name: str | None = field(default=None, compare=False)
    raw: dict[str, Any] | None = field(default=None, repr=False, compare=False)
    # How the source file was laid out (separators, final newline), so saving reproduces it.
    text_format: tuple[tuple[str, str], str] = field(default=((", ", ": "), ""), repr=False, compare=False)

    # ----- reading and writing -------------------------------------------------------------
    @classmethod
    def from_dict(cls, d: Any, *, source: str | None = None, name: str | None = None) -> Level:
        """Parse the original format; errors are :class:`LevelError` naming ``source`` and the
        field path, e.g. ``world.objects.Ball.radius: expected a number``."""
        top = Ctx(source, "")
        d = mapping(d, top)
        w = mapping(required(d, "world", top), top.at("world"))
        wctx = top.at("world")
        objs_raw = mapping(required(w, "objects", wctx), wctx.at("objects"))
        objects = {n: parse_object(n, o, wctx.at("objects").at(n)) for n, o in objs_raw.items()}
        blocks_raw = mapping(w.get("blocks") or {}, wctx.at("blocks"))
        blocks = {n: Block.parse(n, b, wctx.at("blocks").at(n)) for n, b in blocks_raw.items()}
        tools_raw = mapping(required(d, "tools", top), top.at("tools"))
        tools = {}
        for tname, polys in tools_raw.items():
            tctx = top.at("tools").at(tname)
            if not isinstance(polys, list) or not polys:
                raise tctx.error("expected a non-empty list of polygons")
            tools[tname] = tuple(convex_clockwise(p, tctx.at(i)) for i, p in enumerate(polys))
        gcond = None
        if w.get("gcond") is not None:
            gcond = GoalCondition.parse(w["gcond"], wctx.at("gcond"))
        defaults = mapping(w.get("defaults") or {}, wctx.at("defaults"))
        for key in ("density", "friction", "elasticity"):
            if key in defaults:
                number(defaults[key], wctx.at("defaults").at(key))
        dims = w.get("dims", [600, 600])
        world = World(
            dims=(number(dims[0], wctx.at("dims").at(0)), number(dims[1], wctx.at("dims").at(1))),
            bts=number(w.get("bts", 0.01), wctx.at("bts")),
            gravity=number(w.get("gravity", 200), wctx.at("gravity")),
            defaults=defaults,
            constraints=w.get("constraints") or {},
            raw=w,
        )
        known = {"world", "tools", "toolNames", "sucText"}
        level = cls(
            objects=objects,
            tools=tools,
            gcond=gcond,
            blocks=blocks,
            world=world,
            tool_names=d.get("toolNames"),
            suc_text=d.get("sucText"),
            extra={k: v for k, v in d.items() if k not in known},
            name=name,
            raw=d,
        )
        level.validate(source)
        return level

    def to_dict(self) -> dict[str, Any]:
        """The original format; unchanged parts are written exactly as they were read."""
        w_raw = self.world.raw or {}
        world: dict[str, Any] = dict(w_raw) if w_raw else {}
        world["dims"] = _keep(
            w_raw,
            "dims",
            [emit_number(self.world.dims[0]), emit_number(self.world.dims[1])],
            lambda v: (float(v[0]), float(v[1])) == self.world.dims,
        )
        world["bts"] = _keep(w_raw, "bts", emit_number(self.world.bts), lambda v: float(v) == self.world.bts)
        world["gravity"] = _keep(
            w_raw, "gravity", emit_number(self.world.gravity), lambda v: float(v) == self.world.gravity
        )
        world["defaults"] = self.world.defaults
        world["objects"] = {n: o.to_dict() for n, o in self.objects.items()}
        world["blocks"] = {n: b.to_dict() for n, b in self.blocks.items()}
        world["constraints"] = self.world.constraints
        world["gcond"] = self.gcond.to_dict() if self.gcond else None
        out: dict[str, Any] = dict(self.raw) if self.raw else {}
        out["world"] = world
        out["tools"] = {
            n: [emit_points(p) for p in polys] if not self._tool_unchanged(n) else self.raw["tools"][n]
            for n, polys in self.tools.items()
        }
        if self.tool_names is not None or "toolNames" in out:
            out["toolNames"] = self.tool_names if self.tool_names is not None else list(self.tools)
        elif not self.raw:
            out["toolNames"] = list(self.tools)
        if self.suc_text is not None:
            out["sucText"] = self.suc_text
        for k, v in self.extra.items():
            out[k] = v
        for k in [k for k in out if k not in self.extra and k not in ("world", "tools", "toolNames", "sucText")]:
            del out[k]
        return out

    def _tool_unchanged(self, name: str) -> bool:
        raw = (self.raw or {}).get("tools", {}).get(name)
        if raw is None:
            return False
        try:
            return tuple(tuple((float(x), float(y)) for x, y in p) for p in raw) == self.tools[name]
        except (TypeError, ValueError):
            return False

    def to_json(self) -> str:
        separators, end = self.text_format
        return json.dumps(self.to_dict(), separators=separators) + end

    def content_hash(self) -> str:
        """SHA-256 of the level's canonical JSON: the key the engine caches built levels by."""
        return self.engine_payload()[0]

    def engine_payload(self) -> tuple[str, dict[str, Any]]:
        """(content hash, original-format dict), kept between calls while nothing is edited:
        serialising a large level costs more than simulating it with the fast paths."""
        stamp = (
            Edits.count,
            tuple(map(id, self.objects.values())),
            tuple(self.objects),
            tuple(map(id, self.blocks.values())),
            tuple(map(id, self.tools.values())),
            tuple(self.tools),
            id(self.gcond),
            id(self.world),
            json.dumps(self.world.defaults, sort_keys=True, default=str),
            len(self.extra),
        )
        cached = self.__dict__.get("_payload")
        if cached is not None and cached[0] == stamp:
            return cached[1], cached[2]
        d = self.to_dict()
        key = hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()
        object.__setattr__(self, "_payload", (stamp, key, d))
        return key, d

    # ----- checks --------------------------------------------------------------------------
    def validate(self, source: str | None = None) -> None:
        """Cross-field checks: the goal condition names objects that exist."""
        if self.gcond is None:
            return
        ctx = Ctx(source, "world.gcond")
        names = set(self.objects) | {PLACED}
        if self.gcond.goal not in self.objects:
            raise ctx.at("goal").error(f"no object named {self.gcond.goal!r}")
        for key, value in (("obj", self.gcond.obj), ("objlist", self.gcond.objlist)):
            if value is None:
                continue
            for n in (value,) if isinstance(value, str) else value:
                if self.gcond.type != "AnyInGoal" and n not in names:
                    raise ctx.at(key).error(f"no object named {n!r}")
        goal = self.objects[self.gcond.goal]
        if self.gcond.type in ("SpecificInGoal", "ManyInGoal", "AnyInGoal") and not isinstance(goal, Container | Goal):
            raise ctx.at("goal").error(
                f"{self.gcond.type} needs a Goal or Container, {self.gcond.goal!r} is a {goal.TYPE}"
            )

    # ----- conveniences --------------------------------------------------------------------
    @property
    def default_density(self) -> float:
        return float(self.world.defaults.get("density", 1))

    def dynamic_objects(self) -> dict[str, WorldObject]:
        return {n: o for n, o in self.objects.items() if o.is_dynamic(self.default_density)}

    @property
    def tool_order(self) -> list[str]:
        return list(self.tool_names) if self.tool_names else list(self.tools)


def _keep(raw: dict[str, Any], key: str, new: Any, unchanged) -> Any:
    if key in raw:
        try:
            if unchanged(raw[key]):
                return raw[key]
        except (TypeError, ValueError, IndexError):
            pass
    return new


def load_level(path: str | Path) -> Level:
    """Read a level file in the original JSON format."""
    p = Path(path)
    try:
        text = p.read_text()
    except OSError as e:
        raise LevelError(f"cannot read level file: {e.strerror}", path=str(p)) from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise LevelError(f"not valid JSON (line {e.lineno}, column {e.colno}: {e.msg})", path=str(p)) from None
    level = Level.from_dict(data, source=str(p), name=p.stem)
    compact = '": ' not in text and '", "' not in text
    level.text_format = ((",", ":") if compact else (", ", ": "), text[len(text.rstrip()) :])
    return level


def save_level(level: Level, path: str | Path) -> None:
    """Write a level in the original JSON format."""
    Path(path).write_text(level.to_json())
