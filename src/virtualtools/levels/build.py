"""Building levels in code: the border walls, shapes in the original format, and a ``Level``.

Every bundled level and every generated one is assembled here, so the format rules (convex
clockwise polygons with y up, the four 2-px border walls, file order) live in one place.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from .. import portable
from ..errors import VirtualToolsError
from ..world import Level

Pt = tuple[float, float]

WALLS: dict[str, list[list[float]]] = {
    "_LeftWall": [[-1, -1], [-1, 601], [1, 601], [1, -1]],
    "_BottomWall": [[-1, -1], [-1, 1], [601, 1], [601, -1]],
    "_RightWall": [[599, -1], [599, 601], [601, 601], [601, -1]],
    "_TopWall": [[-1, 599], [-1, 601], [601, 601], [601, 599]],
}
DEFAULTS = {"density": 1, "friction": 0.5, "elasticity": 0.5, "color": "black", "bk_color": "white"}


class DegenerateLevel(VirtualToolsError):
    """A drawn or designed level is unusable; ``reason`` names why (e.g. ``no-action-succeeds``)."""

    def __init__(self, reason: str, detail: str = ""):
        self.reason = reason
        super().__init__(f"{reason}: {detail}" if detail else reason)


def _r(v: float) -> float:
    # Two decimals keep files readable; the engine reads floats either way.
    return round(float(v), 2)


def rect(x0: float, y0: float, x1: float, y1: float) -> list[list[float]]:
    """An axis-aligned rectangle, clockwise with y up."""
    if not (x1 > x0 and y1 > y0):
        raise DegenerateLevel("empty-rectangle", f"({x0}, {y0})-({x1}, {y1})")
    return [[_r(x0), _r(y0)], [_r(x0), _r(y1)], [_r(x1), _r(y1)], [_r(x1), _r(y0)]]


def clockwise(points: Sequence[Pt]) -> list[list[float]]:
    """The points ordered clockwise (y up) around their mean; they must form a convex polygon."""
    cx = portable.seq_sum(p[0] for p in points) / len(points)
    cy = portable.seq_sum(p[1] for p in points) / len(points)
    ordered = sorted(points, key=lambda p: -portable.atan2(p[1] - cy, p[0] - cx))
    return [[_r(x), _r(y)] for x, y in ordered]


def regular(n: int, radius: float, centre: Pt = (0.0, 0.0)) -> list[list[float]]:
    """A regular n-gon, clockwise (the original tools approximate circles this way)."""
    return clockwise(
        [
            (
                centre[0] + radius * portable.cos(2 * math.pi * k / n),
                centre[1] + radius * portable.sin(2 * math.pi * k / n),
            )
            for k in range(n)
        ]
    )


class Scene:
    """An ordered collection of objects; ``level()`` turns it into a :class:`Level`."""

    def __init__(self) -> None:
        self.objects: dict[str, dict[str, Any]] = {
            n: {"type": "Poly", "color": "black", "density": 0, "vertices": v} for n, v in WALLS.items()
        }
        self.blocks: dict[str, dict[str, Any]] = {}

    def _add(self, name: str, record: dict[str, Any]) -> str:
        if name in self.objects:
            raise DegenerateLevel("duplicate-name", name)
        self.objects[name] = record
        return name

    def poly(
        self, name: str, vertices: list[list[float]], *, dynamic: bool = False, color: str | None = None, **extra: Any
    ) -> str:
        color = color or ("blue" if dynamic else "black")
        return self._add(
            name, {"type": "Poly", "color": color, "density": 1 if dynamic else 0, "vertices": vertices, **extra}
        )

    def box(self, name: str, x0: float, y0: float, x1: float, y1: float, **kw: Any) -> str:
        return self.poly(name, rect(x0, y0, x1, y1), **kw)

    def compound(self, name: str, polys: list[list[list[float]]], *, color: str = "blue", **extra: Any) -> str:
        return self._add(name, {"type": "Compound", "color": color, "density": 1, "polys": polys, **extra})

    def ball(
        self, name: str, x: float, y: float, r: float, *, color: str = "red", dynamic: bool = True, **extra: Any
    ) -> str:
        return self._add(
            name,
            {
                "type": "Ball",
                "color": color,
                "density": 1 if dynamic else 0,
                "position": [_r(x), _r(y)],
                "radius": _r(r),
                **extra,
            },
        )

    def cup(
        self,
        name: str,
        x0: float,
        x1: float,
        y_bottom: float,
        height: float,
        *,
        width: float = 10,
        dynamic: bool = False,
        color: str = "green",
    ) -> str:
        """A U-shaped Container whose wall centre-lines run at x0, x1 and y_bottom."""
        pts = [
            [_r(x0), _r(y_bottom + height)],
            [_r(x0), _r(y_bottom)],
            [_r(x1), _r(y_bottom)],
            [_r(x1), _r(y_bottom + height)],
        ]
        outer = "blue" if dynamic else "black"
        return self._add(
            name,
            {
                "type": "Container",
                "color": outer,
                "density": 1 if dynamic else 0,
                "points": pts,
                "width": width,
                "innerColor": color,
                "outerColor": outer,
            },
        )

    def goal(self, name: str, x0: float, y0: float, x1: float, y1: float) -> str:
        return self._add(name, {"type": "Goal", "color": "green", "density": 0, "vertices": rect(x0, y0, x1, y1)})

    def block(self, name: str, x0: float, y0: float, x1: float, y1: float) -> str:
        self.blocks[name] = {"color": "grey", "vertices": rect(x0, y0, x1, y1)}
        return name

    def level(
        self,
        tools: dict[str, list[list[list[float]]]],
        gcond: dict[str, Any],
        text: str,
        *,
        name: str | None = None,
        meta: dict[str, Any] | None = None,
    ) -> Level:
        d: dict[str, Any] = {
            "world": {
                "dims": [600, 600],
                "bts": 0.01,
                "gravity": 200,
                "defaults": dict(DEFAULTS),
                "objects": self.objects,
                "blocks": self.blocks,
                "constraints": {},
                "gcond": gcond,
            },
            "tools": tools,
            "toolNames": list(tools),
            "sucText": text,
        }
        if meta is not None:
            d["meta"] = meta
        return Level.from_dict(d, name=name)


def in_goal(goal: str, obj: str, duration: float = 2) -> dict[str, Any]:
    return {"type": "SpecificInGoal", "goal": goal, "obj": obj, "duration": duration}


def many_in_goal(goal: str, objs: Sequence[str], duration: float = 2) -> dict[str, Any]:
    return {"type": "ManyInGoal", "goal": goal, "objlist": list(objs), "duration": duration}


def touch(a: str, b: str, duration: float = 0) -> dict[str, Any]:
    return {"type": "SpecificTouch", "goal": a, "obj": b, "duration": duration}
