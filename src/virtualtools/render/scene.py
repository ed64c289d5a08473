"""Draw a level with matplotlib: the backdrop of the placement maps, the report and the envs.

Colours follow the game: grey blocked regions, black static objects, blue dynamic objects (an
object's own colour wins, so targets are red and goals green), containers as walls in their
outer colour with the interior in their inner colour at half alpha, and the placed tool in blue.
Everything is drawn in world coordinates (600 x 600, y up).
"""

from __future__ import annotations

import io
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Polygon

from ..world.level import Level
from ..world.objects import Ball, Compound, Container, Goal, Poly, Segment, WorldObject

Vec = tuple[float, float]
State = Mapping[str, tuple[float, float, float]]

STATIC_COLOR = "black"
DYNAMIC_COLOR = "blue"
BLOCK_COLOR = "grey"
TOOL_COLOR = "blue"
GOAL_COLOR = "green"
# Each tool's colour wherever placements of different tools are told apart (maps, demo, explain).
TOOL_COLORS = {"obj1": "#ff7f0e", "obj2": "#9467bd", "obj3": "#17becf"}
EXTRA_TOOL_COLORS = ["#8c564b", "#e377c2", "#bcbd22"]


def tool_color(name: str, order: Sequence[str] = ()) -> str:
    """The colour of tool ``name`` (by its place in ``order`` when it is not obj1-obj3)."""
    if name in TOOL_COLORS:
        return TOOL_COLORS[name]
    i = list(order).index(name) if name in order else abs(hash(name))
    return EXTRA_TOOL_COLORS[i % len(EXTRA_TOOL_COLORS)]


def draw_level(
    ax: Axes,
    level: Level,
    *,
    placement: tuple[str, Sequence[float]] | None = None,
    state: State | None = None,
    show_tools: bool = False,
) -> Axes:
    """Draw ``level`` into ``ax`` in world coordinates.

    Args:
        ax: the axes to draw into; its limits, aspect and ticks are set here.
        level: the level to draw.
        placement: ``(tool_name, (x, y))`` draws that tool, in blue, placed at ``(x, y)``.
        state: body positions ``name -> (x, y, angle)`` (centroid, radians), e.g. a final state
            of ``reference/final_states.csv``; dynamic objects named there are drawn moved. The
            entry ``PLACED`` moves the placed tool.
        show_tools: also draw the three tools, small, along the top edge (a legend of shapes).
    """
    width, height = level.world.dims
    state = state or {}
    for block in level.blocks.values():
        _polygon(ax, block.vertices, _color(block.color, BLOCK_COLOR), zorder=1)
    for name, obj in level.objects.items():
        dynamic = obj.is_dynamic(level.default_density)
        pose = state.get(name) if dynamic else None
        _draw_object(ax, obj, dynamic, pose)
    if placement is not None:
        tool, (px, py) = placement[0], placement[1]
        polys = _tool_polys(level, tool)
        moved = [[(x + px, y + py) for x, y in p] for p in polys]
        if "PLACED" in state:
            moved = _moved(moved, _compound_centroid(moved), state["PLACED"])
        for p in moved:
            _polygon(ax, p, TOOL_COLOR, zorder=4)
    if show_tools:
        _draw_tool_legend(ax, level)
    ax.set_xlim(0, width)
    ax.set_ylim(0, height)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    return ax


PANEL = 150  # px: the original's tool strip beside the 600-px scene (ORIGINAL-SEMANTICS, drawWorldWithTools)
TOOL_BOX = 96  # px: each tool's box in it, at x = 630 and y = 137 + 110 i from the top
BOX_COLORS = ("magenta", "gold", "cyan")  # the original's box borders (magenta, yellow, cyan)


def render_level(
    level: Level,
    path: str | Path | None = None,
    *,
    size: int = 300,
    title: str | None = None,
    placement: tuple[str, Sequence[float]] | None = None,
    state: State | None = None,
    tools: bool = False,
) -> bytes:
    """Render ``level`` to a PNG ``size`` px high (and as wide, or wider by the tool panel) and
    return its bytes (also written to ``path`` when given). ``tools``: the three tools beside the
    scene in their boxes, at the scene's scale, as the original game's panel shows them."""
    dpi = 100
    width, height = level.world.dims
    wide = (width + PANEL) / width if tools else 1.0
    fig = Figure(figsize=(size * wide / dpi, size / dpi), dpi=dpi)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0, 0, 1 / wide, 1))
    draw_level(ax, level, placement=placement, state=state)
    if tools:
        draw_tool_panel(fig.add_axes((1 / wide, 0, 1 - 1 / wide, 1)), level)
    if title:
        ax.text(0.5, 0.98, title, transform=ax.transAxes, ha="center", va="top", fontsize=9)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    data = buf.getvalue()
    if path is not None:
        Path(path).write_bytes(data)
    return data


# ----- objects ---------------------------------------------------------------------------------
def _draw_object(ax: Axes, obj: WorldObject, dynamic: bool, pose: tuple[float, float, float] | None) -> None:
    default = DYNAMIC_COLOR if dynamic else STATIC_COLOR
    color = _color(obj.color, default)
    z = 3 if dynamic else 2
    if isinstance(obj, Ball):
        (cx, cy), angle = obj.position, 0.0
        if pose is not None:
            cx, cy, angle = pose
        _ball(ax, (cx, cy), obj.radius, angle, color, z)
    elif isinstance(obj, Goal):
        _polygon(ax, obj.vertices, _color(obj.color, GOAL_COLOR), alpha=0.5, zorder=z)
    elif isinstance(obj, Poly):
        (verts,) = _posed([list(obj.vertices)], pose)
        _polygon(ax, verts, color, zorder=z)
    elif isinstance(obj, Compound):
        for p in _posed([list(p) for p in obj.polys], pose):
            _polygon(ax, p, color, zorder=z)
    elif isinstance(obj, Segment):
        (pts,) = _posed([[obj.p1, obj.p2]], pose, centroid=_midpoint(obj.p1, obj.p2))
        _thick_line(ax, pts, obj.width, color, z)
    elif isinstance(obj, Container):
        (pts,) = _posed([list(obj.points)], pose)
        if obj.inner_color is not None:
            _polygon(ax, pts, _color(obj.inner_color, GOAL_COLOR), alpha=0.5, zorder=z - 0.5)
        _thick_line(ax, pts, obj.width, _color(obj.outer_color, color), z)


def _ball(ax: Axes, centre: Vec, radius: float, angle: float, color: Any, z: float) -> None:
    ax.add_patch(Circle(centre, radius, facecolor=color, edgecolor="none", zorder=z))
    # Three white dots on a ring: a rolled ball shows its rotation.
    for k in range(3):
        a = angle + k * 2 * math.pi / 3
        dot = (centre[0] + 0.6 * radius * math.cos(a), centre[1] + 0.6 * radius * math.sin(a))
        ax.add_patch(Circle(dot, max(radius * 0.13, 1.0), facecolor="white", edgecolor="none", zorder=z + 0.1))


def _polygon(ax: Axes, verts: Sequence[Vec], color: Any, *, alpha: float = 1.0, zorder: float = 2) -> None:
    ax.add_patch(Polygon(list(verts), closed=True, facecolor=color, edgecolor="none", alpha=alpha, zorder=zorder))


def _thick_line(ax: Axes, pts: Sequence[Vec], width: float, color: Any, z: float) -> None:
    """A polyline ``width`` world units thick: one quad per edge plus a disc at each joint."""
    for (x1, y1), (x2, y2) in zip(pts, pts[1:], strict=False):
        length = math.hypot(x2 - x1, y2 - y1) or 1.0
        nx, ny = -(y2 - y1) / length * width / 2, (x2 - x1) / length * width / 2
        _polygon(ax, [(x1 + nx, y1 + ny), (x2 + nx, y2 + ny), (x2 - nx, y2 - ny), (x1 - nx, y1 - ny)], color, zorder=z)
    for p in pts:
        ax.add_patch(Circle(p, width / 2, facecolor=color, edgecolor="none", zorder=z))


def draw_tool_panel(ax: Axes, level: Level) -> Axes:
    """The level's tools in the original's panel: a strip PANEL px wide beside the scene, one
    TOOL_BOX-px box per tool (in ``toolNames`` order, bordered as the original borders them),
    each tool drawn at the scene's scale around its placement point at the box's centre (a tool
    larger than its box is scaled down to fit, and says so), its name under it."""
    height = level.world.dims[1]
    ax.add_patch(Polygon([(0, 0), (0, height), (PANEL, height), (PANEL, 0)], closed=True, color="#eeeeee", zorder=0))
    for i, name in enumerate(level.tool_order):
        left, top = 30.0, height - 137.0 - 110.0 * i
        bottom = top - TOOL_BOX
        box = [(left, bottom), (left, top), (left + TOOL_BOX, top), (left + TOOL_BOX, bottom)]
        ax.add_patch(Polygon(box, closed=True, facecolor="white", edgecolor=BOX_COLORS[i % 3], lw=2, zorder=1))
        polys = _tool_polys(level, name)
        reach = max(abs(c) for p in polys for v in p for c in v)
        k = min(1.0, (TOOL_BOX / 2 - 3) / reach) if reach else 1.0
        cx, cy = left + TOOL_BOX / 2, bottom + TOOL_BOX / 2
        for p in polys:
            _polygon(ax, [(cx + k * x, cy + k * y) for x, y in p], TOOL_COLOR, zorder=2)
        label = name if k == 1.0 else f"{name} ({k:.0%} size)"  # short: the panel is narrow
        ax.text(cx, bottom - 6, label, ha="center", va="top", fontsize=7, zorder=3)
    ax.set_xlim(0, PANEL)
    ax.set_ylim(0, height)
    ax.set_xticks([])
    ax.set_yticks([])
    for side in ax.spines.values():
        side.set_visible(False)
    return ax


def _draw_tool_legend(ax: Axes, level: Level) -> None:
    width, height = level.world.dims
    names = level.tool_order
    for i, name in enumerate(names):
        cx, cy = width * (i + 1) / (len(names) + 1), height - 40
        for p in _tool_polys(level, name):
            _polygon(ax, [(cx + 0.4 * x, cy + 0.4 * y) for x, y in p], TOOL_COLOR, alpha=0.6, zorder=5)


def _tool_polys(level: Level, tool: str) -> tuple[tuple[Vec, ...], ...]:
    try:
        return level.tools[tool]
    except KeyError:
        raise KeyError(f"level {level.name!r} has no tool {tool!r}; its tools are {sorted(level.tools)}") from None


# ----- geometry --------------------------------------------------------------------------------
def _posed(
    polys: list[list[Vec]], pose: tuple[float, float, float] | None, *, centroid: Vec | None = None
) -> list[list[Vec]]:
    if pose is None:
        return polys
    return _moved(polys, centroid or _compound_centroid(polys), pose)


def _moved(polys: list[list[Vec]], centroid: Vec, pose: tuple[float, float, float]) -> list[list[Vec]]:
    """Rotate about the body's initial centroid by ``angle`` and move it to ``(x, y)`` (the engine
    places each body at its centroid, angle 0, so a state is a rigid motion of the file's shape)."""
    x, y, angle = pose
    c, s = math.cos(angle), math.sin(angle)
    out = []
    for p in polys:
        out.append(
            [
                (
                    x + c * (px - centroid[0]) - s * (py - centroid[1]),
                    y + s * (px - centroid[0]) + c * (py - centroid[1]),
                )
                for px, py in p
            ]
        )
    return out


def _area_centroid(verts: Sequence[Vec]) -> tuple[float, Vec]:
    a = cx = cy = 0.0
    for (x1, y1), (x2, y2) in zip(verts, list(verts[1:]) + [verts[0]], strict=True):
        cross = x1 * y2 - x2 * y1
        a += cross
        cx += (x1 + x2) * cross
        cy += (y1 + y2) * cross
    if abs(a) < 1e-12:
        n = len(verts)
        return 0.0, (sum(p[0] for p in verts) / n, sum(p[1] for p in verts) / n)
    return abs(a) / 2, (cx / (3 * a), cy / (3 * a))


def _compound_centroid(polys: Sequence[Sequence[Vec]]) -> Vec:
    parts = [_area_centroid(p) for p in polys]
    total = sum(a for a, _ in parts)
    if total <= 0:
        return parts[0][1]
    return (sum(a * c[0] for a, c in parts) / total, sum(a * c[1] for a, c in parts) / total)


def _midpoint(a: Vec, b: Vec) -> Vec:
    return ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2)


def _color(value: Any, default: str) -> Any:
    """A level colour (CSS name or [r, g, b(, a)] in 0..255) as matplotlib understands it."""
    if value is None:
        return default
    if isinstance(value, list | tuple):
        scale = 255.0 if any(c > 1 for c in value[:3]) else 1.0
        rgb = [c / scale for c in value[:3]]
        return (*rgb, value[3] if len(value) > 3 else 1.0)
    return value


__all__ = ["draw_level", "render_level"]
