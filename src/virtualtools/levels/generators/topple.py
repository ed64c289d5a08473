"""Topple (tipping and angular motion, after the paper's Falling): a red ball rests on a tall
blue column standing on the floor; tip the column so the ball lands in the cup beside it."""

from __future__ import annotations

from ..build import DegenerateLevel, Scene, in_goal
from .base import Params, Template

VERSION = 1
RANGES = {
    "col_x": (120, 260),
    "col_w": (30, 50),
    "col_h": (150, 300),
    "ball_r": (11, 15),
    "gap": (20, 90),  # column to cup
    "cup_w": (80, 130),
    "cup_h": (40, 80),
}


def build(p: Params, tools) -> object:
    s = Scene()
    x0, w, h, r = p["col_x"], p["col_w"], p["col_h"], p["ball_r"]
    s.box("Column", x0, 1, x0 + w, h, dynamic=True)
    s.ball("Ball", x0 + w / 2, h + r, r)
    c0 = x0 + w + p["gap"]
    c1 = c0 + p["cup_w"]
    if c1 > 590:
        raise DegenerateLevel("cup-outside-world")
    s.cup("Goal", c0, c1, 6, p["cup_h"])
    return s.level(tools, in_goal("Goal", "Ball"), "Get the red ball into the green cup")


def region(p: Params):
    x0, w, h = p["col_x"], p["col_w"], p["col_h"]
    return (x0 - 50, h + 2 * p["ball_r"] + 5, x0 + w / 2, h + 130)


TEMPLATE = Template("Topple", VERSION, __doc__.split("\n")[0], RANGES, build, region)
