"""Delivery (the placed tool is the target): the cup sits under a no-placement zone at the foot
of a slope; drop the tool on the slope so it slides or rolls into the cup ("obj": "PLACED")."""

from __future__ import annotations

from ..build import DegenerateLevel, Scene, clockwise, in_goal
from .base import Params, Template

VERSION = 1
RANGES = {
    "slope_x0": (20, 120),
    "slope_w": (160, 260),
    "slope_top": (250, 380),
    "slope_foot": (80, 160),
    "cup_w": (60, 100),
    "cup_h": (40, 60),
}


def build(p: Params, tools) -> object:
    s = Scene()
    x0, x1 = p["slope_x0"], p["slope_x0"] + p["slope_w"]
    top, foot = p["slope_top"], p["slope_foot"]
    if top - foot < 80:
        raise DegenerateLevel("slope-too-flat")
    s.poly("Slope", clockwise([(x0, foot - 20), (x0, top), (x1, foot), (x1, foot - 20)]))
    s.box("Stand", x0, 0, x1, foot - 20)
    c0, c1 = x1 + 15, x1 + 15 + p["cup_w"]
    if c1 > 590:
        raise DegenerateLevel("cup-outside-world")
    s.cup("Goal", c0, c1, 6, p["cup_h"])
    s.block("NoDrop", c0 - 10, p["cup_h"] + 12, min(c1 + 60, 598), 598)
    return s.level(tools, in_goal("Goal", "PLACED", 1), "Get a tool into the green cup")


def region(p: Params):
    x0, x1 = p["slope_x0"], p["slope_x0"] + p["slope_w"]
    return (x0, p["slope_foot"], x1, p["slope_top"] + 120)


TEMPLATE = Template("Delivery", VERSION, __doc__.split("\n")[0], RANGES, build, region)
