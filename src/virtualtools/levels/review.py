"""A level's design review: what ``vtools check`` reports beyond the validator, and what
``vtools run`` refuses.

The validator (``world.validate``) refuses what the engine cannot build. A level can build and
still be a mistake:

* **errors**, what cannot be played: no goal condition (nothing can ever succeed);
* **warnings**, what is almost surely a mistake: objects that overlap at the start (the engine
  pops them apart in the first steps), a tool with no legal placement anywhere on the grid, a
  goal that is met with no action, and a level that no legal grid placement of any tool solves.

``vtools check`` prints both and exits 1 on an error (with ``--strict``, on a warning too).
``vtools run`` refuses a level with an error, and also one that its agents cannot play: a tool
with no legal placement (the agents pick their tool uniformly, S2.1) or, for the object prior,
a level without a dynamic object. Both say so in the words of :func:`review`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from itertools import combinations
from typing import Any

from ..world import Level
from ..world.geometry import container_walls
from ..world.objects import Ball, Compound, Container, Poly, Segment, WorldObject

# px: deeper than this at the start is an overlap. Not less: the paper's Table_A, Table_B and
# Unsupport rest a strut 1.0 px into the floor, on purpose.
OVERLAP_TOLERANCE = 2.0
GRID_STEP = 20  # px: the grid on which "no legal placement" and "no tool solves" are judged

Prim = tuple[str, Any]  # ("poly", vertices) or ("circle", (centre, radius))


@dataclass(frozen=True)
class Finding:
    """One thing the review found: ``severity`` "error" or "warning", what it concerns
    (``where``: object or tool names) and a message that says how to fix it."""

    severity: str
    code: str
    message: str
    where: tuple[str, ...] = ()

    def __str__(self) -> str:
        return f"{self.severity}: {self.message}"


def review(
    level: Level,
    *,
    rates: dict[str, Any] | None = None,
    no_action_solves: bool | None = None,
    grid_step: int = GRID_STEP,
    progress: Callable[[int], None] | None = None,
) -> list[Finding]:
    """Every finding on ``level``, errors first. ``rates`` (tool -> ``levels.grid_rate.GridRate``)
    and ``no_action_solves`` are computed here when not given (they cost simulations)."""
    out = [f for f in (_no_goal(level),) if f]
    out += overlaps(level)
    if rates is None:
        from .grid_rate import OFFSET, grid_rate

        rates = {t: grid_rate(level, t, step=grid_step, offset=OFFSET, progress=progress) for t in level.tool_order}
    for tool, r in rates.items():
        if r.legal == 0:
            out.append(unplaceable(tool, grid_step))
    if level.gcond is not None:
        if no_action_solves is None:
            from .batch import no_action_succeeds

            no_action_solves = no_action_succeeds(level)
        if no_action_solves:
            out.append(
                Finding(
                    "warning",
                    "solved-without-action",
                    "the goal is met with no action at all: move the target or the goal so that a tool is needed",
                )
            )
        elif rates and all(r.successes == 0 for r in rates.values()) and any(r.legal for r in rates.values()):
            out.append(
                Finding(
                    "warning",
                    "unsolved-on-grid",
                    f"no legal placement of any tool on a {grid_step}-px grid solves the level: check that it "
                    "can be solved (vtools show LEVEL --tool obj1 --at X,Y draws a try)",
                    tuple(rates),
                )
            )
    return sorted(out, key=lambda f: f.severity != "error")


def errors(findings: Sequence[Finding]) -> list[Finding]:
    return [f for f in findings if f.severity == "error"]


def _no_goal(level: Level) -> Finding | None:
    if level.gcond is not None:
        return None
    return Finding(
        "error",
        "no-goal",
        "the level has no goal condition (world.gcond is null), so nothing can ever succeed: add one, e.g. "
        '{"type": "SpecificInGoal", "goal": "Goal", "obj": "Ball", "duration": 3} (docs/level-format.md)',
    )


def unplaceable(tool: str, grid_step: int = GRID_STEP) -> Finding:
    """The finding for a tool that fits nowhere (shared by ``check`` and ``run``)."""
    return Finding(
        "warning",
        "tool-fits-nowhere",
        f"tool {tool!r} has no legal placement on a {grid_step}-px grid of the world: it overlaps something "
        "wherever it goes; make it smaller or free some space",
        (tool,),
    )


def play_problems(level: Level, tools: dict[str, bool], grid_step: int = GRID_STEP) -> list[Finding]:
    """What keeps the agents from playing ``level``: its errors, and every tool that
    ``tools[name]`` (has a legal placement) says fits nowhere."""
    out = [f for f in (_no_goal(level),) if f]
    return out + [unplaceable(t, grid_step) for t, ok in tools.items() if not ok]


# ----- overlaps at the start --------------------------------------------------------------------
def overlaps(level: Level, tolerance: float = OVERLAP_TOLERANCE) -> list[Finding]:
    """Pairs of objects (at least one of them dynamic) whose solid shapes overlap at the start
    by more than ``tolerance`` px. Goals and no-placement blocks are not solid."""
    density = level.default_density
    solid = {n: _prims(o) for n, o in level.objects.items()}
    solid = {n: p for n, p in solid.items() if p}
    found = []
    for a, b in combinations(solid, 2):
        oa, ob = level.objects[a], level.objects[b]
        if not (oa.is_dynamic(density) or ob.is_dynamic(density)):
            continue  # static parts of the scenery may meet (walls, floors)
        depth = max(_depth(p, q) for p in solid[a] for q in solid[b])
        if depth > tolerance:
            found.append(
                Finding(
                    "warning",
                    "overlap",
                    f"objects {a!r} and {b!r} overlap by {depth:.1f} px at the start: the engine will push them "
                    "apart in the first steps; move one of them",
                    (a, b),
                )
            )
    return found


def _prims(obj: WorldObject) -> list[Prim]:
    if isinstance(obj, Ball):
        return [("circle", (tuple(obj.position), float(obj.radius)))]
    if isinstance(obj, Poly):
        return [("poly", [tuple(v) for v in obj.vertices])]
    if isinstance(obj, Compound):
        return [("poly", [tuple(v) for v in p]) for p in obj.polys]
    if isinstance(obj, Container):
        return [("poly", q) for q in container_walls(obj.points, obj.width / 2)]
    if isinstance(obj, Segment):
        (x1, y1), (x2, y2), r = obj.p1, obj.p2, obj.width / 2
        length = math.sqrt((x2 - x1) ** 2 + (y2 - y1) ** 2) or 1.0
        nx, ny = -(y2 - y1) / length * r, (x2 - x1) / length * r
        body = [(x1 + nx, y1 + ny), (x2 + nx, y2 + ny), (x2 - nx, y2 - ny), (x1 - nx, y1 - ny)]
        return [("poly", body), ("circle", ((x1, y1), r)), ("circle", ((x2, y2), r))]
    return []  # goals and anything not solid


def _depth(p: Prim, q: Prim) -> float:
    """How deep two convex primitives overlap (0 when apart)."""
    if p[0] == "circle" and q[0] == "circle":
        (c1, r1), (c2, r2) = p[1], q[1]
        return max(0.0, r1 + r2 - math.dist(c1, c2))
    if p[0] == "circle":
        p, q = q, p
    if q[0] == "circle":
        (c, r) = q[1]
        return max(0.0, r - _signed_distance(p[1], c))
    return max(0.0, _sat(p[1], q[1]))


def _edges(poly: Sequence[tuple[float, float]]):
    for i, a in enumerate(poly):
        b = poly[(i + 1) % len(poly)]
        yield a, b


def _sat(a: Sequence[tuple[float, float]], b: Sequence[tuple[float, float]]) -> float:
    """The smallest overlap of two convex polygons' projections over their edge normals
    (negative when a separating axis exists)."""
    least = math.inf
    for poly in (a, b):
        for (x1, y1), (x2, y2) in _edges(poly):
            nx, ny = y2 - y1, x1 - x2
            n = math.sqrt(nx * nx + ny * ny)
            if n == 0:
                continue
            pa = [(x * nx + y * ny) / n for x, y in a]
            pb = [(x * nx + y * ny) / n for x, y in b]
            least = min(least, min(max(pa) - min(pb), max(pb) - min(pa)))
    return least


def _signed_distance(poly: Sequence[tuple[float, float]], c: tuple[float, float]) -> float:
    """Distance from ``c`` to the polygon's boundary, negative inside."""
    cx, cy = c
    best = math.inf
    inside = True
    for (x1, y1), (x2, y2) in _edges(poly):
        dx, dy = x2 - x1, y2 - y1
        L = dx * dx + dy * dy
        t = 0.0 if L == 0 else max(0.0, min(1.0, ((cx - x1) * dx + (cy - y1) * dy) / L))
        best = min(best, math.dist((cx, cy), (x1 + t * dx, y1 + t * dy)))
        if dx * (cy - y1) - dy * (cx - x1) > 0:  # left of a clockwise edge (y up): outside
            inside = False
    return -best if inside else best
