"""Parsing the original level format's values, with errors that name the field path.

The original files may write numbers as strings ("density": "1", "duration": "3" in
Falling_v2, ORIGINAL-SEMANTICS §2.2), so a string in JSON's number syntax is read as that number;
any other string, a bool or a non-finite value is refused. Parsers are idempotent (a parsed
value parses to itself), which lets records run them again on values given in code. The raw
value is kept by the caller, so that saving writes the file back exactly as it was.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from typing import Any

from ..errors import LevelError
from .geometry import Vec, simple_convex_problem
from .limits import MAX_DENSITY, MIN_DENSITY

_JSON_NUMBER = re.compile(r"-?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?")


class Ctx:
    """Where a value sits: the file (if any) and the dotted field path."""

    def __init__(self, file: str | None, field: str):
        self.file = file
        self.field = field

    def at(self, key: str | int) -> Ctx:
        return Ctx(self.file, f"{self.field}.{key}" if self.field else str(key))

    def error(self, message: str) -> LevelError:
        return LevelError(message, path=self.file, field=self.field or None)

    def relocate(self, err: LevelError) -> LevelError:
        """``err`` (raised with a path relative to this place) with this file and path in front."""
        inner = err.field or ""
        field = f"{self.field}.{inner}" if self.field and inner else self.field or inner
        return LevelError(err.reason, path=self.file or err.path, field=field or None)


def _show(v: Any) -> str:
    text = repr(v)
    return text if len(text) <= 60 else text[:57] + "..."


def number(v: Any, ctx: Ctx) -> float:
    """A finite number; a string is accepted only in JSON's number syntax."""
    if isinstance(v, bool) or not isinstance(v, int | float | str):
        raise ctx.error(f"expected a number, got {type(v).__name__} {_show(v)}")
    if isinstance(v, str) and not _JSON_NUMBER.fullmatch(v):
        raise ctx.error(f"expected a number, got {_show(v)}")
    try:
        x = float(v)
    except OverflowError:
        x = math.inf
    if not math.isfinite(x):
        raise ctx.error(f"expected a finite number, got {_show(v)}")
    return x


def bounded(v: Any, ctx: Ctx, lo: float, hi: float, what: str = "a number") -> float:
    x = number(v, ctx)
    if not lo <= x <= hi:
        raise ctx.error(f"expected {what} in [{lo:g}, {hi:g}] (see virtualtools.world.limits), got {x:g}")
    return x


def density(v: Any, ctx: Ctx) -> float:
    """0 (static) or a positive density a dynamic body can have."""
    x = number(v, ctx)
    if x != 0 and not MIN_DENSITY <= x <= MAX_DENSITY:
        raise ctx.error(
            f"expected 0 (static) or a density in [{MIN_DENSITY:g}, {MAX_DENSITY:g}] for a dynamic object, got {x:g}"
        )
    return x


def vec(v: Any, ctx: Ctx) -> Vec:
    if not isinstance(v, list | tuple) or len(v) != 2:
        raise ctx.error(f"expected a point [x, y], got {_show(v)}")
    return (number(v[0], ctx.at(0)), number(v[1], ctx.at(1)))


def points(v: Any, ctx: Ctx, minimum: int = 1) -> tuple[Vec, ...]:
    if not isinstance(v, list | tuple):
        raise ctx.error(f"expected a list of points, got {type(v).__name__} {_show(v)}")
    if len(v) < minimum:
        raise ctx.error(f"expected at least {minimum} points, got {len(v)}")
    return tuple(vec(p, ctx.at(i)) for i, p in enumerate(v))


def convex_clockwise(v: Any, ctx: Ctx) -> tuple[Vec, ...]:
    """A polygon as the engine needs it: simple, convex, listed clockwise (y up)."""
    poly = points(v, ctx, minimum=3)
    problem = simple_convex_problem(poly)
    if problem:
        raise ctx.error(f"a polygon must be convex and clockwise (y up); this one {problem}")
    return poly


def polygons(v: Any, ctx: Ctx) -> tuple[tuple[Vec, ...], ...]:
    if not isinstance(v, list | tuple) or not v:
        raise ctx.error(f"expected a non-empty list of polygons, got {_show(v)}")
    if all(_is_point(p) for p in v):  # one polygon where a list of them belongs
        raise ctx.error(
            "expected a list of polygons, got one polygon (a list of points): wrap it in one more pair of "
            "brackets, [[[x, y], ...]]"
        )
    return tuple(convex_clockwise(p, ctx.at(i)) for i, p in enumerate(v))


def _is_point(p: Any) -> bool:
    return isinstance(p, list | tuple) and len(p) == 2 and all(isinstance(c, int | float | str) for c in p)


def name_list(v: Any, ctx: Ctx) -> tuple[str, ...]:
    if not isinstance(v, list | tuple) or not all(isinstance(s, str) for s in v):
        raise ctx.error(f"expected a list of object names, got {_show(v)}")
    return tuple(v)


def text(v: Any, ctx: Ctx) -> str:
    if not isinstance(v, str):
        raise ctx.error(f"expected a string, got {type(v).__name__} {_show(v)}")
    return v


def mapping(v: Any, ctx: Ctx) -> dict[str, Any]:
    if not isinstance(v, dict):
        raise ctx.error(f"expected an object {{...}}, got {type(v).__name__} {_show(v)}")
    return v


def required(d: dict[str, Any], key: str, ctx: Ctx) -> Any:
    if key not in d:
        raise ctx.at(key).error("missing")
    return d[key]


def emit_number(x: float) -> int | float:
    """Write a number the way the original files do: integers without a decimal point."""
    return int(x) if float(x).is_integer() and abs(x) < 2**53 else x


def emit_vec(v: Vec) -> list[int | float]:
    return [emit_number(v[0]), emit_number(v[1])]


def emit_points(ps: tuple[Vec, ...]) -> list[list[int | float]]:
    return [emit_vec(p) for p in ps]


class Field:
    """One JSON key of a record: how to read it, how to write it, and its attribute."""

    def __init__(
        self,
        key: str,
        attr: str,
        parse: Callable[[Any, Ctx], Any],
        emit: Callable[[Any], Any],
        optional: bool = False,
    ):
        self.key, self.attr, self.parse, self.emit, self.optional = key, attr, parse, emit, optional


def parse_fields(obj: Any, fields: list[Field]) -> None:
    """Normalise a frozen record's attributes in place with their parsers (``__post_init__``)."""
    top = Ctx(None, "")
    for f in fields:
        value = getattr(obj, f.attr)
        if value is None and f.optional:
            continue
        object.__setattr__(obj, f.attr, f.parse(value, top.at(f.key)))


def emit_record(obj: Any, fields: list[Field], raw: dict[str, Any] | None, head: dict[str, Any]):
    """Write a record back: keep each raw value (and key order, and unknown keys) where the
    parsed value is unchanged, so unedited levels save byte-for-byte as they were loaded."""
    out: dict[str, Any] = dict(raw) if raw is not None else dict(head)
    for f in fields:
        value = getattr(obj, f.attr)
        if raw is not None and f.key in raw:
            if raw[f.key] is None and value is None:
                continue
            try:
                if f.parse(raw[f.key], Ctx(None, f.key)) == value:
                    continue
            except LevelError:  # a raw value that no longer parses is replaced
                pass
        if value is None and f.optional:
            out.pop(f.key, None)
            continue
        out[f.key] = f.emit(value)
    return out
