"""Dominoes (indirect launching: chaining, after the paper's Chaining): a row of blue dominoes
stands on a shelf before a red ball at its edge; topple the first so the chain pushes the ball
off into the cup."""

from __future__ import annotations

from ..build import DegenerateLevel, Scene, in_goal
from .base import Params, Template

VERSION = 1
RANGES = {
    "shelf_w": (300, 420),
    "shelf_h": (100, 220),
    "count": (3, 5.99),
    "dom_h": (45, 70),
    "spacing": (25, 40),
    "ball_r": (11, 15),
    "cup_w": (80, 120),
}


def build(p: Params, tools) -> object:
    s = Scene()
    sw, sh, r = p["shelf_w"], p["shelf_h"], p["ball_r"]
    s.box("Shelf", 0, 0, sw, sh)
    bx = sw - r - 4
    s.ball("Ball", bx, sh + r, r)
    n, sp, dh = int(p["count"]), p["spacing"], p["dom_h"]
    x = bx - r - 10 - sp * (n - 1) - 8
    if x < 20:
        raise DegenerateLevel("dominoes-off-shelf")
    for i in range(n):
        s.box(f"Domino{i + 1}", x + i * sp, sh, x + i * sp + 8, sh + dh, dynamic=True)
    c0 = sw + 10
    c1 = c0 + p["cup_w"]
    if c1 > 590:
        raise DegenerateLevel("cup-outside-world")
    s.cup("Goal", c0, c1, 6, 60)
    return s.level(tools, in_goal("Goal", "Ball"), "Get the red ball into the green cup")


def region(p: Params):
    sw, sh, r = p["shelf_w"], p["shelf_h"], p["ball_r"]
    n, sp = int(p["count"]), p["spacing"]
    x = sw - 2 * r - 14 - sp * (n - 1) - 8
    return (x - 60, sh + p["dom_h"] - 20, x + 20, sh + p["dom_h"] + 100)


TEMPLATE = Template("Dominoes", VERSION, __doc__.split("\n")[0], RANGES, build, region)
