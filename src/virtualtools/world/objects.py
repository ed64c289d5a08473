"""The objects of a level (ORIGINAL-SEMANTICS §2.2): typed records that read and write the
original JSON format losslessly."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

from .fields import (
    Ctx,
    Field,
    Tracked,
    Vec,
    convex_clockwise,
    emit_number,
    emit_points,
    emit_record,
    mapping,
    number,
    points,
    required,
    vec,
)

Color = Any  # a CSS name or an [r, g, b(, a)] list, kept exactly as written


def _color(v: Any, ctx: Ctx) -> Color:
    if isinstance(v, str) or v is None:
        return v
    if isinstance(v, list) and len(v) in (3, 4) and all(isinstance(c, int | float) for c in v):
        return v
    raise ctx.error(f"expected a colour name or [r, g, b(, a)], got {v!r}")


def _same(v: Any) -> Any:
    return v


def _polys(v: Any, ctx: Ctx) -> tuple[tuple[Vec, ...], ...]:
    if not isinstance(v, list) or not v:
        raise ctx.error("expected a non-empty list of polygons")
    return tuple(convex_clockwise(p, ctx.at(i)) for i, p in enumerate(v))


def _opt_number(v: Any, ctx: Ctx) -> float | None:
    return None if v is None else number(v, ctx)


_COMMON = [
    Field("color", "color", _color, _same, optional=True),
    Field("density", "density", _opt_number, emit_number, optional=True),
    Field("friction", "friction", _opt_number, emit_number, optional=True),
    Field("elasticity", "elasticity", _opt_number, emit_number, optional=True),
    Field(
        "velocity",
        "velocity",
        lambda v, c: None if v is None else vec(v, c),
        lambda v: [emit_number(v[0]), emit_number(v[1])],
        optional=True,
    ),
]


@dataclass(eq=True)
class WorldObject(Tracked):
    """Fields every object has. ``density`` 0 means static; ``None`` means the world default."""

    name: str
    color: Color = None
    density: float | None = None
    friction: float | None = None
    elasticity: float | None = None
    velocity: Vec | None = None
    raw: dict[str, Any] | None = field(default=None, repr=False, compare=False)

    TYPE: ClassVar[str] = ""
    FIELDS: ClassVar[list[Field]] = []

    def is_dynamic(self, default_density: float = 1.0) -> bool:
        d = default_density if self.density is None else self.density
        return d != 0

    def to_dict(self) -> dict[str, Any]:
        return emit_record(
            self, [Field("type", "TYPE", _same, _same)] + _COMMON + self.FIELDS, self.raw, {"type": self.TYPE}
        )

    @classmethod
    def parse(cls, name: str, d: dict[str, Any], ctx: Ctx) -> WorldObject:
        values = {f.attr: f.parse(d.get(f.key), ctx.at(f.key)) for f in _COMMON}
        for f in cls.FIELDS:
            if f.optional:
                values[f.attr] = f.parse(d.get(f.key), ctx.at(f.key)) if f.key in d else None
            else:
                values[f.attr] = f.parse(required(d, f.key, ctx), ctx.at(f.key))
        return cls(name=name, raw=d, **values)


@dataclass(eq=True)
class Poly(WorldObject):
    vertices: tuple[Vec, ...] = ()
    TYPE: ClassVar[str] = "Poly"
    FIELDS: ClassVar[list[Field]] = [Field("vertices", "vertices", convex_clockwise, emit_points)]


@dataclass(eq=True)
class Ball(WorldObject):
    position: Vec = (0.0, 0.0)
    radius: float = 0.0
    TYPE: ClassVar[str] = "Ball"
    FIELDS: ClassVar[list[Field]] = [
        Field("position", "position", vec, lambda v: [emit_number(v[0]), emit_number(v[1])]),
        Field("radius", "radius", lambda v, c: _positive(number(v, c), c), emit_number),
    ]


@dataclass(eq=True)
class Segment(WorldObject):
    p1: Vec = (0.0, 0.0)
    p2: Vec = (0.0, 0.0)
    width: float = 0.0
    TYPE: ClassVar[str] = "Segment"
    FIELDS: ClassVar[list[Field]] = [
        Field("p1", "p1", vec, lambda v: [emit_number(v[0]), emit_number(v[1])]),
        Field("p2", "p2", vec, lambda v: [emit_number(v[0]), emit_number(v[1])]),
        Field("width", "width", lambda v, c: _positive(number(v, c), c), emit_number),
    ]


@dataclass(eq=True)
class Container(WorldObject):
    """A cup: solid walls along an open polyline plus a goal sensor through its points (§3.3)."""

    points: tuple[Vec, ...] = ()
    width: float = 0.0
    inner_color: Color = None
    outer_color: Color = None
    TYPE: ClassVar[str] = "Container"
    FIELDS: ClassVar[list[Field]] = [
        Field("points", "points", lambda v, c: points(v, c, minimum=3), emit_points),
        Field("width", "width", lambda v, c: _positive(number(v, c), c), emit_number),
        Field("innerColor", "inner_color", _color, _same, optional=True),
        Field("outerColor", "outer_color", _color, _same, optional=True),
    ]


@dataclass(eq=True)
class Compound(WorldObject):
    polys: tuple[tuple[Vec, ...], ...] = ()
    TYPE: ClassVar[str] = "Compound"
    FIELDS: ClassVar[list[Field]] = [Field("polys", "polys", _polys, lambda ps: [emit_points(p) for p in ps])]


@dataclass(eq=True)
class Goal(WorldObject):
    """A static goal region: a sensor polygon with no collision response (§3.5)."""

    vertices: tuple[Vec, ...] = ()
    TYPE: ClassVar[str] = "Goal"
    FIELDS: ClassVar[list[Field]] = [Field("vertices", "vertices", convex_clockwise, emit_points)]

    def is_dynamic(self, default_density: float = 1.0) -> bool:
        return False


def _positive(x: float, ctx: Ctx) -> float:
    if x <= 0:
        raise ctx.error(f"expected a positive number, got {x}")
    return x


OBJECT_TYPES: dict[str, type[WorldObject]] = {cls.TYPE: cls for cls in (Poly, Ball, Segment, Container, Compound, Goal)}


def parse_object(name: str, d: Any, ctx: Ctx) -> WorldObject:
    d = mapping(d, ctx)
    kind = required(d, "type", ctx)
    cls = OBJECT_TYPES.get(kind)
    if cls is None:
        raise ctx.at("type").error(f"unknown object type {kind!r}; expected one of {sorted(OBJECT_TYPES)}")
    return cls.parse(name, d, ctx)


@dataclass(eq=True)
class Block(Tracked):
    """A grey no-placement region: a sensor that only makes placements illegal (§2.2)."""

    name: str
    vertices: tuple[Vec, ...]
    color: Color = None
    raw: dict[str, Any] | None = field(default=None, repr=False, compare=False)

    FIELDS: ClassVar[list[Field]] = [
        Field("color", "color", _color, _same, optional=True),
        Field("vertices", "vertices", convex_clockwise, emit_points),
    ]

    def to_dict(self) -> dict[str, Any]:
        return emit_record(self, self.FIELDS, self.raw, {})

    @classmethod
    def parse(cls, name: str, d: Any, ctx: Ctx) -> Block:
        d = mapping(d, ctx)
        return cls(
            name=name,
            vertices=convex_clockwise(required(d, "vertices", ctx), ctx.at("vertices")),
            color=_color(d.get("color"), ctx.at("color")),
            raw=d,
        )
