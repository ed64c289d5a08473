"""The checks across a level's parts, run on every level built (records check themselves):

* names: no object or block is named ``PLACED`` (the placed tool's name); block names differ
  from object names; ``toolNames`` lists each tool exactly once;
* a dynamic Segment has two distinct ends (else chipmunk-js asserts on its zero moment);
* ranges against ``world.dims`` (:mod:`virtualtools.world.limits`): object and block
  coordinates within one world size of the world, radii and widths at most max(w, h), tool
  vertices within max(w, h) of the placement point;
* at least one tool, and at least one static shape (a static object, a goal or a block):
  chipmunk-js 6.1.1 cannot step a world whose static index is empty;
* the goal condition names objects that exist (the Specific types' target, ManyInGoal's list,
  AnyInGoal's exclusions may also be ``PLACED``), and the in-goal types' goal is a Goal or a
  Container.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from .fields import Ctx
from .goal import PLACED
from .limits import MIN_SIZE
from .objects import Container, Goal, Segment

if TYPE_CHECKING:
    from .level import Level


def check_level(level: Level, top: Ctx) -> None:
    objs = top.at("world").at("objects")
    blocks = top.at("world").at("blocks")
    for where, names in ((objs, level.objects), (blocks, level.blocks)):
        if PLACED in names:
            raise where.at(PLACED).error(f"{PLACED!r} is the placed tool's name; an object or block may not have it")
    for n in level.blocks:
        if n in level.objects:
            raise blocks.at(n).error(f"the name {n!r} is already an object's; names must be unique")
    _check_ranges(level, top)
    if not level.tools:
        raise top.at("tools").error("expected at least one tool")
    if level.tool_names is not None:
        names = level.tool_names
        if len(set(names)) != len(names) or set(names) != set(level.tools):
            raise top.at("toolNames").error(f"expected each of the tools {list(level.tools)} once, got {list(names)}")
    density = level.default_density
    if not level.blocks and all(o.is_dynamic(density) for o in level.objects.values()):
        raise objs.error(
            "expected at least one static object, goal or block: the engine cannot step a world without one"
        )
    for n, o in level.objects.items():
        if isinstance(o, Segment) and o.is_dynamic(density) and math.dist(o.p1, o.p2) < MIN_SIZE:
            raise objs.at(n).error(
                f"a dynamic Segment needs ends at least {MIN_SIZE:g} px apart (its moment would be 0), got {list(o.p1)}"
                f" and {list(o.p2)}"
            )
    if level.gcond is not None:
        _check_goal(level, top.at("world").at("gcond"))


def _check_ranges(level: Level, top: Ctx) -> None:
    w, h = level.world.dims
    size = max(w, h)
    for group, records in (("objects", level.objects), ("blocks", level.blocks)):
        for n, rec in records.items():
            ctx = top.at("world").at(group).at(n)
            for path, kind, v in rec.geometry():
                if kind == "point" and not (-w <= v[0] <= 2 * w and -h <= v[1] <= 2 * h):
                    raise _at(ctx, path).error(
                        f"expected a point within one world size of the world (x in [{-w:g}, {2 * w:g}],"
                        f" y in [{-h:g}, {2 * h:g}]), got {list(v)}"
                    )
                if kind == "length" and v > size:
                    raise _at(ctx, path).error(f"expected at most the world size {size:g} px, got {v:g}")
    for n, polys in level.tools.items():
        for i, poly in enumerate(polys):
            for j, (x, y) in enumerate(poly):
                if abs(x) > size or abs(y) > size:
                    raise (
                        top.at("tools")
                        .at(n)
                        .at(i)
                        .at(j)
                        .error(f"expected a vertex within {size:g} px of the placement point, got {[x, y]}")
                    )


def _at(ctx: Ctx, path: str) -> Ctx:
    for part in path.split("."):
        ctx = ctx.at(part)
    return ctx


def _check_goal(level: Level, ctx: Ctx) -> None:
    g = level.gcond
    assert g is not None
    goal = level.objects.get(g.goal)
    if goal is None:
        raise ctx.at("goal").error(f"no object named {g.goal!r}; the objects are {list(level.objects)}")
    if g.type in ("SpecificInGoal", "ManyInGoal", "AnyInGoal") and not isinstance(goal, Container | Goal):
        raise ctx.at("goal").error(f"{g.type} needs a Goal or Container, {g.goal!r} is a {goal.TYPE}")
    for path, name in g.references():
        if name != PLACED and name not in level.objects:
            raise _at(ctx, path).error(f"no object named {name!r} (nor {PLACED!r}, the placed tool)")
