"""Basic (direct launching, after the paper's Basic): a ball rests on a table; knock it off
the edge into the cup on the floor beside the table."""

from __future__ import annotations

from ..build import DegenerateLevel, Scene, in_goal
from .base import Params, Template

VERSION = 1
RANGES = {
    "table_w": (180, 320),  # table width from the left wall
    "table_h": (120, 300),
    "ball_r": (11, 18),
    "ball_from_edge": (30, 120),  # ball centre to the table's right edge
    "gap": (10, 90),  # table edge to the cup's left wall
    "cup_w": (60, 110),
}


def build(p: Params, tools) -> object:
    s = Scene()
    tw, th, r = p["table_w"], p["table_h"], p["ball_r"]
    s.box("Table", 0, 0, tw, th)
    bx = tw - p["ball_from_edge"]
    if bx - r < 20:
        raise DegenerateLevel("ball-off-table")
    s.ball("Ball", bx, th + r, r)
    x0 = tw + p["gap"]
    x1 = x0 + p["cup_w"]
    if x1 > 580:
        raise DegenerateLevel("cup-outside-world")
    s.cup("Goal", x0, x1, 6, min(90, th - 20))
    return s.level(tools, in_goal("Goal", "Ball"), "Get the red ball into the green cup")


def region(p: Params):
    bx = p["table_w"] - p["ball_from_edge"]
    top = p["table_h"] + 2 * p["ball_r"]
    return (bx - 70, top + 5, bx + 20, top + 160)


TEMPLATE = Template("Basic", VERSION, __doc__.split("\n")[0], RANGES, build, region)
