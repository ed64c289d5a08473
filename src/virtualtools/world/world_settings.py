"""The ``world`` settings of a level (ORIGINAL-SEMANTICS §2.1): size, gravity, defaults."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

from ..errors import LevelError
from .fields import Ctx, Field, Vec, bounded, density, emit_number, emit_record, emit_vec, mapping, parse_fields
from .frozen import FrozenDict, freeze, thaw
from .limits import MAX_BTS, MAX_DIM, MAX_ELASTICITY, MAX_FRICTION, MAX_GRAVITY, MIN_DIM
from .objects import _color

DEFAULTS = {"density": 1, "friction": 0.5, "elasticity": 0.5, "color": "black", "bk_color": "white"}
_MATERIAL = {"density": 1.0, "friction": 0.5, "elasticity": 0.5}  # the engine's fallbacks


def _dims(v: Any, ctx: Ctx) -> Vec:
    if not isinstance(v, list | tuple) or len(v) != 2:
        raise ctx.error(f"expected [width, height], got {v!r}")
    return tuple(bounded(x, ctx.at(i), MIN_DIM, MAX_DIM, "a size in px") for i, x in enumerate(v))  # type: ignore[return-value]


def _defaults(v: Any, ctx: Ctx) -> Mapping[str, Any]:
    d = mapping(v, ctx)
    checks = {
        "density": density,
        "friction": lambda x, c: bounded(x, c, 0, MAX_FRICTION, "a friction"),
        "elasticity": lambda x, c: bounded(x, c, 0, MAX_ELASTICITY, "an elasticity"),
        "color": _color,
        "bk_color": _color,
    }
    for key, check in checks.items():
        if key in d:
            check(d[key], ctx.at(key))
    return freeze(d)


def _constraints(v: Any, ctx: Ctx) -> Mapping[str, Any]:
    return freeze(mapping(v, ctx))


@dataclass(frozen=True)
class World:
    """The scene settings of ``world``: ``dims`` [w, h] px, ``bts`` (not read by the engine,
    which steps 0.01 s as the original ToolPicker does), ``gravity`` (px/s², pulling down),
    ``defaults`` (materials and colours of objects that omit them) and ``constraints``
    (ignored, as the original loaders ignore it)."""

    dims: Vec = (600.0, 600.0)
    bts: float = 0.01
    gravity: float = 200.0
    defaults: Mapping[str, Any] = field(default_factory=lambda: FrozenDict(DEFAULTS))
    constraints: Mapping[str, Any] = field(default_factory=FrozenDict)
    raw: Mapping[str, Any] | None = field(default=None, repr=False, compare=False)

    FIELDS: ClassVar[list[Field]] = [
        Field("dims", "dims", _dims, emit_vec),
        Field("bts", "bts", lambda v, c: _bts(v, c), emit_number),
        Field("gravity", "gravity", lambda v, c: bounded(v, c, -MAX_GRAVITY, MAX_GRAVITY, "a gravity"), emit_number),
        Field("defaults", "defaults", _defaults, thaw),
        Field("constraints", "constraints", _constraints, thaw),
    ]

    def __post_init__(self) -> None:
        parse_fields(self, self.FIELDS)
        object.__setattr__(self, "raw", None if self.raw is None else freeze(self.raw))

    def replace(self, **changes: Any) -> World:
        """A copy with ``changes`` applied (and checked)."""
        return dataclasses.replace(self, **changes)

    def material_defaults(self) -> dict[str, float]:
        """density, friction and elasticity for objects that omit them, as the engine reads them."""
        return {k: float(self.defaults.get(k, v)) for k, v in _MATERIAL.items()}

    def emit(self) -> dict[str, Any]:
        head = dict.fromkeys(("dims", "bts", "gravity", "defaults", "objects", "blocks", "constraints", "gcond"))
        return emit_record(self, self.FIELDS, self.raw, head)

    @classmethod
    def parse(cls, w: Any, ctx: Ctx) -> World:
        w = mapping(w, ctx)
        try:
            return cls(
                dims=w.get("dims", [600, 600]),
                bts=w.get("bts", 0.01),
                gravity=w.get("gravity", 200),
                defaults={} if w.get("defaults") is None else w["defaults"],
                constraints={} if w.get("constraints") is None else w["constraints"],
                raw=w,
            )
        except LevelError as e:
            raise ctx.relocate(e) from None


def _bts(v: Any, ctx: Ctx) -> float:
    x = bounded(v, ctx, 0, MAX_BTS, "a time step (s)")
    if x == 0:
        raise ctx.error("expected a time step > 0")
    return x
