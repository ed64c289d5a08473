"""A small rasteriser for observations and ``rgb_array`` frames: the scene as ``uint8`` arrays.

It draws what :mod:`virtualtools.render.scene` draws (same colours and layering: grey blocks,
black static objects, blue dynamic ones unless coloured, goals and container interiors at half
alpha, the placed tool in blue) with PIL instead of matplotlib: a 90 x 90 frame costs about a
millisecond instead of tens, and no matplotlib import. Shapes are drawn ``SUPERSAMPLE`` times
larger and box-filtered down, so thin objects stay visible at 90 px.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from functools import lru_cache
from typing import Any

import numpy as np
from PIL import Image, ImageColor, ImageDraw

from .. import portable
from ..world.level import Level
from ..world.objects import Ball, Compound, Container, Goal, Poly, Segment, WorldObject

Vec = tuple[float, float]
SUPERSAMPLE = 4
WHITE = (255, 255, 255)
STATIC, DYNAMIC, BLOCK, TOOL, GOAL = "black", "blue", "grey", "blue", "green"
TOOL_BOX = 90.0  # every tool of the game fits in a 90 x 90 px box (S3.2)
# Trajectory lines in rgb_array frames: one colour per object, after matplotlib's tab10.
PATH_COLORS = [(214, 39, 40), (44, 160, 44), (255, 127, 14), (148, 103, 189), (23, 190, 207), (140, 86, 75)]


@lru_cache(maxsize=256)
def _named(name: str) -> tuple[int, int, int]:
    try:
        return ImageColor.getrgb(name)[:3]
    except ValueError:
        return (0, 0, 0)  # a colour PIL does not know is drawn black, as a browser would


def rgb(value: Any, default: str) -> tuple[tuple[int, int, int], float]:
    """A level colour (CSS name or [r, g, b(, a)], in 0..255 or 0..1) as (RGB 0..255, alpha)."""
    if value is None:
        return _named(default), 1.0
    if isinstance(value, list | tuple):
        scale = 1.0 if any(c > 1 for c in value[:3]) else 255.0
        alpha = float(value[3]) if len(value) > 3 else 1.0
        return tuple(int(round(min(255.0, max(0.0, c * scale)))) for c in value[:3]), alpha  # type: ignore[return-value]
    return _named(str(value)), 1.0


def _blend(color: tuple[int, int, int], alpha: float) -> tuple[int, int, int]:
    """``color`` at ``alpha`` over the white background (goals and cup interiors are see-through)."""
    return tuple(int(round(alpha * c + (1 - alpha) * 255)) for c in color)  # type: ignore[return-value]


class Canvas:
    """World coordinates (y up) onto a square image of ``size`` pixels."""

    def __init__(self, size: int, dims: Vec, *, supersample: int = SUPERSAMPLE):
        self.size, self.ss = int(size), int(supersample)
        px = self.size * self.ss
        self.image = Image.new("RGB", (px, px), WHITE)
        self.draw = ImageDraw.Draw(self.image)
        self.scale = px / max(dims)
        self.height = dims[1]

    def xy(self, p: Vec) -> tuple[float, float]:
        return (p[0] * self.scale, (self.height - p[1]) * self.scale)

    def polygon(self, verts: Sequence[Vec], color: tuple[int, int, int]) -> None:
        if len(verts) >= 3:
            self.draw.polygon([self.xy(p) for p in verts], fill=color)

    def disc(self, centre: Vec, radius: float, color: tuple[int, int, int]) -> None:
        x, y = self.xy(centre)
        r = max(radius * self.scale, 0.5)
        self.draw.ellipse((x - r, y - r, x + r, y + r), fill=color)

    def thick_line(self, pts: Sequence[Vec], width: float, color: tuple[int, int, int]) -> None:
        """A polyline ``width`` world units thick: a quad per edge, a disc at each joint."""
        for (x1, y1), (x2, y2) in zip(pts, pts[1:]):
            length = portable.hypot(x2 - x1, y2 - y1) or 1.0
            nx, ny = -(y2 - y1) / length * width / 2, (x2 - x1) / length * width / 2
            self.polygon([(x1 + nx, y1 + ny), (x2 + nx, y2 + ny), (x2 - nx, y2 - ny), (x1 - nx, y1 - ny)], color)
        for p in pts:
            self.disc(p, width / 2, color)

    def line(self, pts: Sequence[Vec], color: tuple[int, int, int], width_px: float = 1.5) -> None:
        if len(pts) >= 2:
            self.draw.line([self.xy(p) for p in pts], fill=color, width=max(1, int(round(width_px * self.ss))))

    def array(self) -> np.ndarray:
        img = self.image
        if self.ss > 1:
            img = img.resize((self.size, self.size), getattr(Image, "Resampling", Image).BOX)  # Pillow < 9.1: no enum
        return np.asarray(img, dtype=np.uint8).copy()


def draw_object(c: Canvas, obj: WorldObject, dynamic: bool) -> None:
    """One object at its initial pose."""
    color, alpha = rgb(obj.color, DYNAMIC if dynamic else STATIC)
    if isinstance(obj, Ball):
        c.disc(obj.position, obj.radius, _blend(color, alpha))
        for k in range(3):  # three white dots, as the game draws balls
            a = k * 2 * math.pi / 3
            dot = (
                obj.position[0] + 0.6 * obj.radius * portable.cos(a),
                obj.position[1] + 0.6 * obj.radius * portable.sin(a),
            )
            c.disc(dot, max(obj.radius * 0.13, 1.0), WHITE)
    elif isinstance(obj, Goal):
        gcol, galpha = rgb(obj.color, GOAL)
        c.polygon(obj.vertices, _blend(gcol, 0.5 * galpha))
    elif isinstance(obj, Poly):
        c.polygon(obj.vertices, _blend(color, alpha))
    elif isinstance(obj, Compound):
        for p in obj.polys:
            c.polygon(p, _blend(color, alpha))
    elif isinstance(obj, Segment):
        c.thick_line([obj.p1, obj.p2], obj.width, _blend(color, alpha))
    elif isinstance(obj, Container):
        if obj.inner_color is not None:
            icol, ialpha = rgb(obj.inner_color, GOAL)
            c.polygon(obj.points, _blend(icol, 0.5 * ialpha))
        ocol, oalpha = rgb(obj.outer_color, DYNAMIC if dynamic else STATIC) if obj.outer_color else (color, alpha)
        c.thick_line(obj.points, obj.width, _blend(ocol, oalpha))


def draw_scene(
    c: Canvas,
    level: Level,
    placement: tuple[str, Vec] | None = None,
    paths: Mapping[str, np.ndarray] | None = None,
) -> None:
    """The level in its initial state, with the placed tool and the objects' paths when given."""
    for block in level.blocks.values():
        col, alpha = rgb(block.color, BLOCK)
        c.polygon(block.vertices, _blend(col, alpha))
    objs = list(level.objects.values())
    dens = level.default_density
    # Layering as render/scene.py: goals under static solids under dynamic objects.
    for obj in sorted(objs, key=lambda o: 0 if isinstance(o, Goal) else (2 if o.is_dynamic(dens) else 1)):
        draw_object(c, obj, obj.is_dynamic(dens))
    if placement is not None:
        tool, (px, py) = placement
        for p in level.tools[tool]:
            c.polygon([(x + px, y + py) for x, y in p], _named(TOOL))
    for i, (_, states) in enumerate(sorted((paths or {}).items())):
        c.line([(float(x), float(y)) for x, y in np.asarray(states)[:, :2]], PATH_COLORS[i % len(PATH_COLORS)])


def scene_image(
    level: Level,
    size: int = 90,
    *,
    placement: tuple[str, Vec] | None = None,
    paths: Mapping[str, np.ndarray] | None = None,
) -> np.ndarray:
    """The scene as a ``(size, size, 3)`` uint8 array (row 0 is the top of the world)."""
    c = Canvas(size, level.world.dims)
    draw_scene(c, level, placement, paths)
    return c.array()


def tool_image(polys: Sequence[Sequence[Vec]], size: int = 30) -> np.ndarray:
    """One tool, blue on white, centred in a ``size`` px square that stands for the game's
    90 x 90 px tool box (a larger tool is shrunk to fit)."""
    pts = np.array([p for poly in polys for p in poly], dtype=float)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    extent = max(TOOL_BOX, float((hi - lo).max()))
    centre = (lo + hi) / 2
    c = Canvas(size, (extent, extent))
    off = extent / 2 - centre
    for p in polys:
        c.polygon([(x + off[0], y + off[1]) for x, y in p], _named(TOOL))
    return c.array()


def tool_images(level: Level, size: int = 30, n_tools: int = 3) -> np.ndarray:
    """``(n_tools, size, size, 3)`` uint8: the level's tools in :attr:`Level.tool_order`."""
    out = np.full((n_tools, size, size, 3), 255, dtype=np.uint8)
    for i, name in enumerate(level.tool_order[:n_tools]):
        out[i] = tool_image(level.tools[name], size)
    return out
