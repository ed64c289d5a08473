"""A level of the Tools game and its original JSON format (ORIGINAL-SEMANTICS §2).

A :class:`Level` is an immutable value: edits return a new level (``replace``, ``with_object``,
``without_object``, ``with_block``, ``with_tool``, ``with_goal``, ``with_world``,
``with_meta``...), and every level, loaded or built, has been checked against the format's
rules and the ranges of :mod:`virtualtools.world.limits` (errors are :class:`LevelError` naming
the file, the field path, what was expected and what was found).

``load_level`` reads a UTF-8 file; ``Level.to_dict``/``save_level`` write it back exactly
(unknown keys, numbers written as strings, key order and layout are kept), so a level loaded and
saved unchanged is byte-identical to its file. ``Level.engine_payload`` is what the engine gets:
the physics only (no ``meta``, colours, text or unknown keys), and its SHA-256, computed once
per level, is the key the engine caches the built level by.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

from ..errors import LevelError
from .fields import Ctx, Vec, emit_points, mapping, polygons, required, text
from .frozen import FrozenDict, check_tree, freeze, thaw
from .goal import GOAL_TYPES, PLACED, GoalCondition
from .objects import Block, WorldObject, parse_object
from .validate import check_level
from .world_settings import World

__all__ = ["GOAL_TYPES", "PLACED", "GoalCondition", "Level", "World", "load_level", "save_level"]

_TOP_KEYS = ("world", "tools", "toolNames", "sucText")
Tool = tuple[tuple[Vec, ...], ...]


class TextFormat(NamedTuple):
    """How a file was laid out, so that saving reproduces it."""

    indent: int | None = None
    separators: tuple[str, str] = (", ", ": ")
    end: str = ""
    ensure_ascii: bool = True


@dataclass(frozen=True, eq=False)
class Level:
    """A level: objects in file order (order matters to the engine), blocks, the goal condition
    and the tools (each a tuple of convex clockwise polygons relative to the placement point).

    Mappings are read-only; dicts, lists and records in the original format given to the
    constructor or to ``replace`` are parsed and checked like a file. Two levels are equal when
    everything but ``name`` (and where they were read from) is equal, object order included;
    the hash is the content hash."""

    objects: Mapping[str, WorldObject]
    tools: Mapping[str, Tool]
    gcond: GoalCondition | None = None
    blocks: Mapping[str, Block] = field(default_factory=FrozenDict)
    world: World = field(default_factory=World)
    tool_names: tuple[str, ...] | None = None
    suc_text: str | None = None
    extra: Mapping[str, Any] = field(default_factory=FrozenDict)
    name: str | None = None
    source: str | None = field(default=None, repr=False)  # the file it was read from, until edited
    raw: Mapping[str, Any] | None = field(default=None, repr=False)
    text_format: TextFormat = field(default=TextFormat(), repr=False)

    def __post_init__(self) -> None:
        top = Ctx(self.source, "")
        set_ = object.__setattr__
        set_(self, "objects", _records(self.objects, top.at("world").at("objects"), WorldObject, parse_object))
        set_(
            self,
            "blocks",
            _records({} if self.blocks is None else self.blocks, top.at("world").at("blocks"), Block, Block.parse),
        )
        tools = mapping(self.tools, top.at("tools"))
        set_(
            self,
            "tools",
            FrozenDict({_key(n, top.at("tools")): polygons(p, top.at("tools").at(n)) for n, p in tools.items()}),
        )
        if isinstance(self.gcond, dict):
            set_(self, "gcond", GoalCondition.parse(self.gcond, top.at("world").at("gcond")))
        elif self.gcond is not None and not isinstance(self.gcond, GoalCondition):
            raise top.at("world").at("gcond").error(f"expected a goal condition, got {self.gcond!r}")
        if isinstance(self.world, dict):
            set_(self, "world", World.parse(self.world, top.at("world")))
        elif not isinstance(self.world, World):
            raise top.at("world").error(f"expected the world settings, got {self.world!r}")
        if self.tool_names is not None:
            names = self.tool_names
            if not isinstance(names, list | tuple) or not all(isinstance(n, str) for n in names):
                raise top.at("toolNames").error(f"expected a list of tool names, got {names!r}")
            set_(self, "tool_names", tuple(names))
        if self.suc_text is not None:
            text(self.suc_text, top.at("sucText"))
        if not isinstance(self.extra, FrozenDict):
            extra = mapping(self.extra, top)
            check_tree(extra, self.source)
            set_(self, "extra", freeze(extra))
        if set(self.extra) & set(_TOP_KEYS):
            raise top.error(f"extra keys must not be the format's own keys {list(_TOP_KEYS)}")
        if self.raw is not None and not isinstance(self.raw, FrozenDict):
            set_(self, "raw", freeze(self.raw))
        check_level(self, top)

    # ----- reading and writing -------------------------------------------------------------
    @classmethod
    def from_dict(cls, d: Any, *, source: str | None = None, name: str | None = None) -> Level:
        """Parse the original format; errors are :class:`LevelError` naming ``source`` and the
        field path, e.g. ``world.objects.Ball.radius: expected a number``."""
        top = Ctx(source, "")
        check_tree(d, source)
        d = freeze(mapping(d, top))
        wctx = top.at("world")
        w = mapping(required(d, "world", top), wctx)
        objs = mapping(required(w, "objects", wctx), wctx.at("objects"))
        objects = {n: parse_object(n, o, wctx.at("objects").at(n)) for n, o in objs.items()}
        blocks = mapping(w.get("blocks") if w.get("blocks") is not None else {}, wctx.at("blocks"))
        gcond = None if w.get("gcond") is None else GoalCondition.parse(w["gcond"], wctx.at("gcond"))
        return cls(
            objects=objects,
            tools=required(d, "tools", top),
            gcond=gcond,
            blocks={n: Block.parse(n, b, wctx.at("blocks").at(n)) for n, b in blocks.items()},
            world=World.parse(w, wctx),
            tool_names=d.get("toolNames"),
            suc_text=d.get("sucText"),
            extra=FrozenDict({k: v for k, v in d.items() if k not in _TOP_KEYS}),
            name=name,
            source=source,
            raw=d,
        )

    def to_dict(self) -> dict[str, Any]:
        """The original format, as a fresh plain dict; unchanged parts are written exactly as
        they were read."""
        world = self.world.emit()
        world["objects"] = {n: o.to_dict() for n, o in self.objects.items()}
        world["blocks"] = {n: b.to_dict() for n, b in self.blocks.items()}
        world["gcond"] = self.gcond.to_dict() if self.gcond else None
        raw = self.raw or {}
        out: dict[str, Any] = dict(raw)
        out["world"] = world
        raw_tools = raw.get("tools") if isinstance(raw.get("tools"), dict) else {}
        out["tools"] = {
            n: raw_tools[n] if _same_tool(raw_tools.get(n), polys) else [emit_points(p) for p in polys]
            for n, polys in self.tools.items()
        }
        if self.tool_names is not None or "toolNames" in out or not raw:
            out["toolNames"] = list(self.tool_names if self.tool_names is not None else self.tools)
        if self.suc_text is not None:
            out["sucText"] = self.suc_text
        else:
            out.pop("sucText", None)
        for k in [k for k in out if k not in _TOP_KEYS and k not in self.extra]:
            del out[k]
        out.update(self.extra)
        return thaw(out)

    def to_json(self) -> str:
        """The level as JSON text: a level loaded from a file and not edited is its file's text,
        byte for byte; otherwise it is written in the layout of the file it came from."""
        text = self.__dict__.get("_source_text")
        if text is not None:
            return text
        f = self.text_format
        return json.dumps(self.to_dict(), indent=f.indent, separators=f.separators, ensure_ascii=f.ensure_ascii) + f.end

    def engine_payload(self) -> tuple[str, Mapping[str, Any]]:
        """(content hash, the read-only dict the engine is sent), computed once per level.

        The dict holds the physics only: ``world.dims``, ``gravity``, the material defaults,
        each object's type, resolved density/friction/elasticity, velocity and geometry, block
        vertices, tools and the goal condition. Not ``meta``, colours, ``sucText``,
        ``toolNames``, ``bts`` (the runner's own 0.01 applies) or unknown keys. The hash is the
        SHA-256 of its JSON, which depends on content alone (object order included)."""
        cached = self.__dict__.get("_engine")
        if cached is None:
            d = self._engine_dict()
            key = hashlib.sha256(json.dumps(d, separators=(",", ":"), allow_nan=False).encode()).hexdigest()
            cached = (key, freeze(d))
            object.__setattr__(self, "_engine", cached)
        return cached

    def content_hash(self) -> str:
        """SHA-256 of the level's physics: the key the engine caches built levels by."""
        return self.engine_payload()[0]

    def _engine_dict(self) -> dict[str, Any]:
        defaults = self.world.material_defaults()
        world = {
            "dims": list(self.world.dims),
            "gravity": self.world.gravity,
            "defaults": defaults,
            "objects": {n: o.engine_record(defaults) for n, o in self.objects.items()},
            "blocks": {n: b.engine_record() for n, b in self.blocks.items()},
            "gcond": self.gcond.engine_record() if self.gcond else None,
        }
        return {"world": world, "tools": {n: thaw(p) for n, p in self.tools.items()}}

    def _identity(self) -> tuple:
        return (
            tuple(self.objects.items()),
            tuple(self.blocks.items()),
            tuple(self.tools.items()),
            self.gcond,
            self.world,
            self.tool_names,
            self.suc_text,
            self.extra,
        )

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Level) and self._identity() == other._identity()

    def __hash__(self) -> int:
        return hash(self.content_hash())

    # ----- edits: each returns a new, checked level ----------------------------------------
    def replace(self, **changes: Any) -> Level:
        """A copy with fields replaced: ``objects``, ``tools``, ``gcond``, ``blocks``, ``world``,
        ``tool_names``, ``suc_text``, ``extra``, ``name``. Values may be records or the original
        format's dicts and lists; the result is checked as a whole."""
        allowed = {"objects", "tools", "gcond", "blocks", "world", "tool_names", "suc_text", "extra", "name"}
        unknown = sorted(set(changes) - allowed)
        if unknown:
            raise TypeError(f"Level.replace() got unknown fields {unknown}; it takes {sorted(allowed)}")
        return dataclasses.replace(self, source=None, **changes)

    def with_object(self, name: str, obj: WorldObject | dict[str, Any]) -> Level:
        """``obj`` (a record, or a dict in the file format) as object ``name``: in place of the
        object of that name (same position in the order) or added last."""
        return self.replace(objects={**self.objects, name: _named(obj, name, "world.objects", parse_object)})

    def without_object(self, name: str) -> Level:
        """The level without object ``name`` (refused if the goal still names it)."""
        _present(self.objects, name, "world.objects", "object")
        return self.replace(objects={n: o for n, o in self.objects.items() if n != name})

    def with_block(self, name: str, block: Block | dict[str, Any]) -> Level:
        """``block`` (a record or a ``{color, vertices}`` dict) as no-placement region ``name``."""
        return self.replace(blocks={**self.blocks, name: _named(block, name, "world.blocks", Block.parse)})

    def without_block(self, name: str) -> Level:
        _present(self.blocks, name, "world.blocks", "block")
        return self.replace(blocks={n: b for n, b in self.blocks.items() if n != name})

    def with_tool(self, name: str, polys: Any) -> Level:
        """Tool ``name`` set to ``polys`` (convex clockwise polygons relative to the placement
        point); a new tool is also appended to ``tool_names``."""
        names = self.tool_names
        if names is not None and name not in names:
            names = (*names, name)
        return self.replace(tools={**self.tools, name: polys}, tool_names=names)

    def without_tool(self, name: str) -> Level:
        _present(self.tools, name, "tools", "tool")
        names = None if self.tool_names is None else tuple(n for n in self.tool_names if n != name)
        return self.replace(tools={n: t for n, t in self.tools.items() if n != name}, tool_names=names)

    def with_goal(self, gcond: GoalCondition | dict[str, Any] | None) -> Level:
        """The level with another goal condition (a record, a dict in the file format, or None)."""
        return self.replace(gcond=gcond)

    def with_world(self, **changes: Any) -> Level:
        """World settings changed: ``dims``, ``bts``, ``gravity``, ``defaults``, ``constraints``."""
        return self.replace(world=self.world.replace(**changes))

    def with_meta(self, meta: Mapping[str, Any] | None) -> Level:
        """The level with its ``meta`` record (generator and certification data, which the
        engine never reads) replaced, or removed with None."""
        extra = {k: v for k, v in self.extra.items() if k != "meta"}
        if meta is not None:
            extra["meta"] = meta
        return self.replace(extra=extra)

    # ----- conveniences --------------------------------------------------------------------
    @property
    def meta(self) -> Mapping[str, Any]:
        """The read-only ``meta`` record ({} when the file has none)."""
        return self.extra.get("meta") or FrozenDict()

    @property
    def default_density(self) -> float:
        return self.world.material_defaults()["density"]

    def dynamic_objects(self) -> dict[str, WorldObject]:
        return {n: o for n, o in self.objects.items() if o.is_dynamic(self.default_density)}

    @property
    def tool_order(self) -> list[str]:
        return list(self.tool_names) if self.tool_names else list(self.tools)


def _key(name: Any, ctx: Ctx) -> str:
    if not isinstance(name, str):
        raise ctx.error(f"expected string names, got {name!r}")
    return name


def _records(value: Any, ctx: Ctx, kind: type, parse) -> FrozenDict:
    out = {}
    for n, rec in mapping(value, ctx).items():
        _key(n, ctx)
        if isinstance(rec, dict):
            rec = parse(n, rec, ctx.at(n))
        elif not isinstance(rec, kind):
            raise ctx.at(n).error(f"expected a {kind.__name__} or a dict in the file format, got {type(rec).__name__}")
        if rec.name != n:
            raise ctx.at(n).error(f"the record is named {rec.name!r}, not {n!r}")
        out[n] = rec
    return FrozenDict(out)


def _named(rec: Any, name: str, where: str, parse) -> Any:
    if isinstance(rec, dict):
        return parse(name, rec, Ctx(None, where).at(name))
    return rec.replace(name=name) if getattr(rec, "name", name) != name else rec


def _present(records: Mapping[str, Any], name: str, where: str, what: str) -> None:
    if name not in records:
        raise LevelError(f"no {what} named {name!r}; there are {list(records)}", field=where)


def _same_tool(raw: Any, polys: Tool) -> bool:
    if raw is None:
        return False
    try:
        return polygons(raw, Ctx(None, "")) == polys
    except LevelError:
        return False


def _text_format(text: str) -> TextFormat:
    body = text.rstrip()
    indented = re.match(r"\{\n( +)\S", body)
    if indented:
        return TextFormat(len(indented.group(1)), (",", ": "), text[len(body) :], text.isascii())
    compact = '": ' not in text and '", "' not in text
    return TextFormat(None, (",", ":") if compact else (", ", ": "), text[len(body) :], text.isascii())


def _no_constant(name: str) -> Any:
    raise ValueError(f"{name} is not a JSON number")


def load_level(path: str | Path) -> Level:
    """Read a level file (UTF-8 JSON in the original format)."""
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as e:
        raise LevelError(f"cannot read level file: {e.strerror or e}", path=str(p)) from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise LevelError(
            f"not UTF-8 text (byte 0x{data[e.start]:02x} at offset {e.start}); save the file as UTF-8", path=str(p)
        ) from None
    return level_from_text(text, source=str(p), name=p.stem)


def level_from_text(text: str, *, source: str | None = None, name: str | None = None) -> Level:
    """A level from its JSON text, checked as :func:`load_level` checks a file (``source``
    names it in errors); saved unchanged, it writes ``text`` back byte for byte."""
    try:
        parsed = json.loads(text, parse_constant=_no_constant)
    except json.JSONDecodeError as e:
        raise LevelError(f"not valid JSON (line {e.lineno}, column {e.colno}: {e.msg})", path=source) from None
    except RecursionError:
        raise LevelError("not a level: JSON nested too deeply", path=source) from None
    except ValueError as e:  # NaN/Infinity, or an integer too long to read
        raise LevelError(f"not valid JSON: {e}", path=source) from None
    level = Level.from_dict(parsed, source=source, name=name)
    object.__setattr__(level, "text_format", _text_format(text))  # part of building it
    # An edit builds a new Level without it, so only the unedited level writes the file back.
    object.__setattr__(level, "_source_text", text)
    return level


def save_level(level: Level, path: str | Path) -> None:
    """Write a level in the original JSON format (UTF-8)."""
    Path(path).write_text(level.to_json(), encoding="utf-8")
