"""Parsing the original level format's values, with errors that name the field path.

The original files write some numbers as strings ("density": "1"), so numbers are coerced
with ``float`` as the original Python loader did; the raw value is kept by the caller so that
saving writes the file back exactly as it was.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from ..errors import LevelError

Vec = tuple[float, float]


class Ctx:
    """Where a value sits: the file (if any) and the dotted field path."""

    def __init__(self, file: str | None, field: str):
        self.file = file
        self.field = field

    def at(self, key: str | int) -> Ctx:
        return Ctx(self.file, f"{self.field}.{key}" if self.field else str(key))

    def error(self, message: str) -> LevelError:
        return LevelError(message, path=self.file, field=self.field)


def number(v: Any, ctx: Ctx) -> float:
    if isinstance(v, bool):
        raise ctx.error(f"expected a number, got {v!r}")
    if isinstance(v, int | float):
        x = float(v)
    elif isinstance(v, str):
        try:
            x = float(v)
        except ValueError:
            raise ctx.error(f"expected a number, got {v!r}") from None
    else:
        raise ctx.error(f"expected a number, got {type(v).__name__} {v!r}")
    if not math.isfinite(x):
        raise ctx.error(f"expected a finite number, got {v!r}")
    return x


def vec(v: Any, ctx: Ctx) -> Vec:
    if not isinstance(v, list | tuple) or len(v) != 2:
        raise ctx.error(f"expected a point [x, y], got {v!r}")
    return (number(v[0], ctx.at(0)), number(v[1], ctx.at(1)))


def points(v: Any, ctx: Ctx, minimum: int = 1) -> tuple[Vec, ...]:
    if not isinstance(v, list | tuple):
        raise ctx.error(f"expected a list of points, got {type(v).__name__}")
    if len(v) < minimum:
        raise ctx.error(f"expected at least {minimum} points, got {len(v)}")
    return tuple(vec(p, ctx.at(i)) for i, p in enumerate(v))


def signed_area(poly: tuple[Vec, ...]) -> float:
    """Area with the engine's convention: clockwise polygons (y up) are positive."""
    s = 0.0
    for i, (x0, y0) in enumerate(poly):
        x1, y1 = poly[(i + 1) % len(poly)]
        s += x0 * y1 - y0 * x1
    return -s / 2


def convex_clockwise(v: Any, ctx: Ctx) -> tuple[Vec, ...]:
    """A polygon as chipmunk-js accepts it: convex, listed clockwise (y up)."""
    poly = points(v, ctx, minimum=3)
    n = len(poly)
    for i in range(n):
        (ax, ay), (bx, by), (cx, cy) = poly[i], poly[(i + 1) % n], poly[(i + 2) % n]
        if (bx - ax) * (cy - ay) - (by - ay) * (cx - ax) > 0:
            raise ctx.error(
                "polygon is not convex and clockwise (y up); chipmunk-js refuses it"
                f" (turns the wrong way at vertex {(i + 1) % n})"
            )
    if signed_area(poly) <= 0:
        raise ctx.error("polygon has no area or is listed counter-clockwise")
    return poly


def mapping(v: Any, ctx: Ctx) -> dict[str, Any]:
    if not isinstance(v, dict):
        raise ctx.error(f"expected an object, got {type(v).__name__}")
    return v


def required(d: dict[str, Any], key: str, ctx: Ctx) -> Any:
    if key not in d:
        raise ctx.at(key).error("missing")
    return d[key]


def emit_number(x: float) -> int | float:
    """Write a number the way the original files do: integers without a decimal point."""
    return int(x) if float(x).is_integer() and abs(x) < 2**53 else x


def emit_points(ps: tuple[Vec, ...]) -> list[list[int | float]]:
    return [[emit_number(x), emit_number(y)] for x, y in ps]


class Edits:
    """Counts attribute assignments on level records after they are built, so a Level can keep
    its serialised form between simulations and notice when anything was edited."""

    count = 0


class Tracked:
    """Mixin for level records: every attribute assignment bumps :class:`Edits`."""

    def __setattr__(self, name: str, value: Any) -> None:
        Edits.count += 1
        object.__setattr__(self, name, value)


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


def emit_record(obj: Any, fields: list[Field], raw: dict[str, Any] | None, head: dict[str, Any]):
    """Write a record back: keep each raw value (and key order, and unknown keys) where the
    parsed value is unchanged, so unedited levels save byte-for-byte as they were loaded."""
    out: dict[str, Any] = dict(raw) if raw is not None else dict(head)
    for f in fields:
        value = getattr(obj, f.attr)
        if raw is not None and f.key in raw:
            try:
                if f.parse(raw[f.key], Ctx(None, f.key)) == value:
                    continue
            except Exception:  # noqa: BLE001 - a raw value we cannot parse is replaced
                pass
        if value is None and f.optional:
            out.pop(f.key, None)
            continue
        out[f.key] = f.emit(value)
    return out
