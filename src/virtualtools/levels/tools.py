"""The tool pool: our own tool shapes, and S3.2's random variants (resized, or rotated by a
multiple of 90°, always fitting the 90 × 90 px box every tool of the game fits in)."""

from __future__ import annotations

import numpy as np

from .build import clockwise, rect, regular

Tool = list[list[list[float]]]  # convex clockwise polygons, relative to the placement point
BOX = 90.0  # every tool fits in a 90 x 90 px box (S3.2)


def _l_shape(w: float, h: float, t: float) -> Tool:
    return [rect(-w / 2, -h / 2, -w / 2 + t, h / 2), rect(-w / 2 + t, -h / 2, w / 2, -h / 2 + t)]


def _t_shape(w: float, h: float, t: float) -> Tool:
    return [rect(-w / 2, h / 2 - t, w / 2, h / 2), rect(-t / 2, -h / 2, t / 2, h / 2 - t)]


POOL: dict[str, Tool] = {
    "slab": [rect(-40, -6, 40, 6)],
    "long_bar": [rect(-45, -4, 45, 4)],
    "block": [rect(-15, -15, 15, 15)],
    "brick": [rect(-25, -12, 25, 12)],
    "post": [rect(-7, -30, 7, 30)],
    "wedge": [clockwise([(-30, -15), (30, -15), (30, 15)])],
    "ramp": [clockwise([(-35, -20), (35, -20), (-35, 20)])],
    "spike": [clockwise([(-15, -25), (15, -25), (0, 25)])],
    "disc": [regular(20, 18)],
    "big_disc": [regular(24, 28)],
    "hexagon": [regular(6, 22)],
    "kite": [clockwise([(0, -28), (20, 0), (0, 18), (-20, 0)])],
    "ell": _l_shape(60, 50, 10),
    "tee": _t_shape(60, 50, 10),
    "cup": [rect(-30, -25, -22, 15), rect(-22, -25, 22, -17), rect(22, -25, 30, 15)],
    "stair": [rect(-30, -20, 0, 0), rect(0, -20, 30, 20)],
}


def _extent(tool: Tool) -> tuple[float, float]:
    pts = np.array([p for poly in tool for p in poly], dtype=float)
    return float(np.ptp(pts[:, 0])), float(np.ptp(pts[:, 1]))


def transform(tool: Tool, *, quarter_turns: int = 0, scale: float = 1.0) -> Tool:
    """Rotate by ``quarter_turns`` × 90° counter-clockwise and scale about the origin, then shrink
    if needed to fit the 90 × 90 box. Rotation and positive scaling keep clockwise winding."""
    out = []
    for poly in tool:
        pts = []
        for x, y in poly:
            for _ in range(quarter_turns % 4):
                x, y = -y, x
            pts.append([x * scale, y * scale])
        out.append(pts)
    w, h = _extent(out)
    shrink = min(1.0, BOX / max(w, h, 1e-9))
    return [[[round(x * shrink, 2), round(y * shrink, 2)] for x, y in poly] for poly in out]


def draw_tools(
    rng: np.random.Generator, k: int = 3, *, scale: tuple[float, float] = (0.7, 1.3), names: list[str] | None = None
) -> dict[str, Tool]:
    """``k`` distinct pool shapes, each rotated by a random multiple of 90° and resized (S3.2)."""
    names = names or sorted(POOL)
    picked = rng.choice(len(names), size=k, replace=False)
    tools = {}
    for i, idx in enumerate(picked):
        turns = int(rng.integers(4))
        s = float(rng.uniform(*scale))
        tools[f"obj{i + 1}"] = transform(POOL[names[int(idx)]], quarter_turns=turns, scale=s)
    return tools
