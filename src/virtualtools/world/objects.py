"""The objects of a level (ORIGINAL-SEMANTICS §2.2): immutable typed records that read and
write the original JSON format losslessly.

A record checks its own values when it is built, from a file or in code (``Poly(name=...,
vertices=[[0, 0], [0, 5], [5, 5], [5, 0]])`` normalises the lists to tuples of floats). Checks
that need the rest of the level (coordinates against ``world.dims``, names, the goal) are the
level's. ``obj.replace(**fields)`` returns an edited copy.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any, ClassVar

from ..errors import LevelError
from .fields import (
    Ctx,
    Field,
    Vec,
    bounded,
    convex_clockwise,
    density,
    emit_number,
    emit_points,
    emit_record,
    emit_vec,
    mapping,
    number,
    parse_fields,
    points,
    polygons,
    required,
    vec,
)
from .frozen import FrozenList, freeze, thaw
from .geometry import container_walls, simple_convex_problem
from .limits import MAX_DIM, MAX_ELASTICITY, MAX_FRICTION, MAX_SPEED, MIN_SIZE

Color = Any  # a CSS name or an [r, g, b(, a)] list, kept exactly as written


def _color(v: Any, ctx: Ctx) -> Color:
    if isinstance(v, str) or v is None:
        return v
    if (
        isinstance(v, list | tuple)
        and len(v) in (3, 4)
        and all(isinstance(c, int | float) and not isinstance(c, bool) and 0 <= c <= 255 for c in v)
    ):
        return FrozenList(v)
    raise ctx.error(f"expected a colour name or [r, g, b(, a)] with components in [0, 255], got {v!r}")


def _same(v: Any) -> Any:
    return v


def _velocity(v: Any, ctx: Ctx) -> Vec:
    vx, vy = vec(v, ctx)
    if math.hypot(vx, vy) > MAX_SPEED:
        raise ctx.error(f"expected a speed of at most {MAX_SPEED:g} px/s (limits.MAX_SPEED), got {[vx, vy]}")
    return vx, vy


def _length(v: Any, ctx: Ctx) -> float:
    x = number(v, ctx)
    if not MIN_SIZE <= x <= MAX_DIM:
        raise ctx.error(f"expected a positive number of px in [{MIN_SIZE:g}, {MAX_DIM:g}], got {x:g}")
    return x


_COMMON = [
    Field("color", "color", _color, thaw, optional=True),
    Field("density", "density", density, emit_number, optional=True),
    Field(
        "friction", "friction", lambda v, c: bounded(v, c, 0, MAX_FRICTION, "a friction"), emit_number, optional=True
    ),
    Field(
        "elasticity",
        "elasticity",
        lambda v, c: bounded(v, c, 0, MAX_ELASTICITY, "an elasticity"),
        emit_number,
        optional=True,
    ),
    Field("velocity", "velocity", _velocity, emit_vec, optional=True),
]
_TYPE = Field("type", "TYPE", lambda v, c: v, _same)


def _raw(raw: Any) -> Any:
    return None if raw is None else freeze(raw)


@dataclass(frozen=True)
class WorldObject:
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

    def __post_init__(self) -> None:
        if not isinstance(self.name, str):
            raise LevelError(f"an object's name is a string, got {self.name!r}")
        parse_fields(self, self.all_fields())
        object.__setattr__(self, "raw", _raw(self.raw))
        self._check()

    def _check(self) -> None:
        """Checks across this record's own fields (none by default)."""

    @classmethod
    def all_fields(cls) -> list[Field]:
        return _COMMON + cls.FIELDS

    def replace(self, **changes: Any) -> WorldObject:
        """A copy with ``changes`` applied (and checked); unchanged fields keep their file form."""
        return dataclasses.replace(self, **changes)

    def is_dynamic(self, default_density: float = 1.0) -> bool:
        d = default_density if self.density is None else self.density
        return d != 0

    def to_dict(self) -> dict[str, Any]:
        return thaw(emit_record(self, [_TYPE, *self.all_fields()], self.raw, {"type": self.TYPE}))

    def geometry(self) -> Iterator[tuple[str, str, Any]]:
        """(field path, "point" or "length", value) for the level's range checks."""
        for f in self.FIELDS:
            v = getattr(self, f.attr)
            if f.key in ("position", "p1", "p2"):
                yield f.key, "point", v
            elif f.key in ("radius", "width"):
                yield f.key, "length", v
            elif f.key in ("vertices", "points"):
                for i, p in enumerate(v):
                    yield f"{f.key}.{i}", "point", p
            elif f.key == "polys":
                for i, poly in enumerate(v):
                    for j, p in enumerate(poly):
                        yield f"polys.{i}.{j}", "point", p

    def engine_record(self, defaults: dict[str, float]) -> dict[str, Any]:
        """What the engine reads of this object: materials resolved, no colours, no unknown keys."""
        out: dict[str, Any] = {"type": self.TYPE}
        for key in ("density", "friction", "elasticity"):
            v = getattr(self, key)
            out[key] = defaults[key] if v is None else v
        if not self.is_dynamic():
            out["density"] = 0.0
        if self.velocity is not None:
            out["velocity"] = list(self.velocity)
        for f in self.FIELDS:
            if f.parse is not _color:
                out[f.key] = thaw(getattr(self, f.attr))
        return out

    @classmethod
    def parse(cls, name: str, d: dict[str, Any], ctx: Ctx) -> WorldObject:
        for f in cls.FIELDS:
            if not f.optional:
                required(d, f.key, ctx)
        try:
            return cls(name=name, raw=d, **{f.attr: d.get(f.key) for f in cls.all_fields()})
        except LevelError as e:
            raise ctx.relocate(e) from None


@dataclass(frozen=True)
class Poly(WorldObject):
    vertices: tuple[Vec, ...] = ()
    TYPE: ClassVar[str] = "Poly"
    FIELDS: ClassVar[list[Field]] = [Field("vertices", "vertices", convex_clockwise, emit_points)]


@dataclass(frozen=True)
class Ball(WorldObject):
    position: Vec = (0.0, 0.0)
    radius: float = 0.0
    TYPE: ClassVar[str] = "Ball"
    FIELDS: ClassVar[list[Field]] = [
        Field("position", "position", vec, emit_vec),
        Field("radius", "radius", _length, emit_number),
    ]


@dataclass(frozen=True)
class Segment(WorldObject):
    p1: Vec = (0.0, 0.0)
    p2: Vec = (0.0, 0.0)
    width: float = 0.0
    TYPE: ClassVar[str] = "Segment"
    FIELDS: ClassVar[list[Field]] = [
        Field("p1", "p1", vec, emit_vec),
        Field("p2", "p2", vec, emit_vec),
        Field("width", "width", _length, emit_number),
    ]


@dataclass(frozen=True)
class Container(WorldObject):
    """A cup: solid walls along an open polyline plus a goal sensor through its points (§3.3)."""

    points: tuple[Vec, ...] = ()
    width: float = 0.0
    inner_color: Color = None
    outer_color: Color = None
    TYPE: ClassVar[str] = "Container"
    FIELDS: ClassVar[list[Field]] = [
        Field("points", "points", lambda v, c: points(v, c, minimum=3), emit_points),
        Field("width", "width", _length, emit_number),
        Field("innerColor", "inner_color", _color, thaw, optional=True),
        Field("outerColor", "outer_color", _color, thaw, optional=True),
    ]

    def _check(self) -> None:
        # The engine builds one convex quad per polyline segment and a sensor through the
        # points (reversed if need be); chipmunk-js asserts on any that is not convex.
        pts = self.points
        problem = simple_convex_problem(pts) and simple_convex_problem(pts[::-1])
        if problem:
            raise LevelError(
                f"the cup's sensor (its points, closed) is not a convex polygon: it {problem}", field="points"
            )
        for i, quad in enumerate(container_walls(pts, self.width / 2)):
            problem = simple_convex_problem(quad)
            if problem:
                raise LevelError(
                    f"the wall from point {i} to point {i + 1} (width {self.width:g}) is not convex: it {problem}",
                    field="points",
                )


@dataclass(frozen=True)
class Compound(WorldObject):
    polys: tuple[tuple[Vec, ...], ...] = ()
    TYPE: ClassVar[str] = "Compound"
    FIELDS: ClassVar[list[Field]] = [Field("polys", "polys", polygons, lambda ps: [emit_points(p) for p in ps])]


@dataclass(frozen=True)
class Goal(WorldObject):
    """A static goal region: a sensor polygon with no collision response (§3.5)."""

    vertices: tuple[Vec, ...] = ()
    TYPE: ClassVar[str] = "Goal"
    FIELDS: ClassVar[list[Field]] = [Field("vertices", "vertices", convex_clockwise, emit_points)]

    def is_dynamic(self, default_density: float = 1.0) -> bool:
        return False


OBJECT_TYPES: dict[str, type[WorldObject]] = {cls.TYPE: cls for cls in (Poly, Ball, Segment, Container, Compound, Goal)}


def parse_object(name: str, d: Any, ctx: Ctx) -> WorldObject:
    d = mapping(d, ctx)
    kind = required(d, "type", ctx)
    cls = OBJECT_TYPES.get(kind) if isinstance(kind, str) else None
    if cls is None:
        raise ctx.at("type").error(f"unknown object type {kind!r}; expected one of {sorted(OBJECT_TYPES)}")
    return cls.parse(name, d, ctx)


@dataclass(frozen=True)
class Block:
    """A grey no-placement region: a sensor that only makes placements illegal (§2.2)."""

    name: str
    vertices: tuple[Vec, ...] = ()
    color: Color = None
    raw: dict[str, Any] | None = field(default=None, repr=False, compare=False)

    FIELDS: ClassVar[list[Field]] = [
        Field("color", "color", _color, thaw, optional=True),
        Field("vertices", "vertices", convex_clockwise, emit_points),
    ]

    def __post_init__(self) -> None:
        if not isinstance(self.name, str):
            raise LevelError(f"a block's name is a string, got {self.name!r}")
        parse_fields(self, self.FIELDS)
        object.__setattr__(self, "raw", _raw(self.raw))

    def replace(self, **changes: Any) -> Block:
        """A copy with ``changes`` applied (and checked)."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        return thaw(emit_record(self, self.FIELDS, self.raw, {}))

    def geometry(self) -> Iterator[tuple[str, str, Any]]:
        for i, p in enumerate(self.vertices):
            yield f"vertices.{i}", "point", p

    def engine_record(self) -> dict[str, Any]:
        return {"vertices": thaw(self.vertices)}

    @classmethod
    def parse(cls, name: str, d: Any, ctx: Ctx) -> Block:
        d = mapping(d, ctx)
        required(d, "vertices", ctx)
        try:
            return cls(name=name, vertices=d["vertices"], color=d.get("color"), raw=d)
        except LevelError as e:
            raise ctx.relocate(e) from None
