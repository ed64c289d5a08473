"""Unbox (destroying structure, after the paper's Unbox): a ball sits on a shelf boxed in by
two blue posts; tip the right post off the shelf so the ball rolls out and drops into the cup."""

from __future__ import annotations

from ..build import DegenerateLevel, Scene, in_goal
from .base import Params, Template

VERSION = 1
RANGES = {
    "shelf_w": (200, 320),
    "shelf_h": (150, 280),
    "box_w": (50, 90),  # inner width between the posts
    "post_h": (50, 90),
    "post_w": (12, 20),
    "ball_r": (11, 15),
    "gap": (0, 60),  # shelf edge to cup
    "cup_w": (80, 120),
}


def build(p: Params, tools) -> object:
    s = Scene()
    sw, sh, r = p["shelf_w"], p["shelf_h"], p["ball_r"]
    s.box("Shelf", 0, 0, sw, sh)
    pw, ph = p["post_w"], p["post_h"]
    right = sw - pw  # the right post stands flush with the shelf edge
    left = right - p["box_w"] - pw
    if left < 20 or p["box_w"] < 2 * r + 10 or ph < 2 * r + 10:
        raise DegenerateLevel("box-does-not-fit")
    s.box("LeftPost", left, sh, left + pw, sh + ph, dynamic=True)
    s.box("RightPost", right, sh, sw, sh + ph, dynamic=True)
    s.ball("Ball", left + pw + p["box_w"] / 2, sh + r, r)
    c0 = sw + p["gap"] + 5
    c1 = c0 + p["cup_w"]
    if c1 > 590:
        raise DegenerateLevel("cup-outside-world")
    s.cup("Goal", c0, c1, 6, 70)
    return s.level(tools, in_goal("Goal", "Ball"), "Get the red ball into the green cup")


def region(p: Params):
    right = p["shelf_w"] - p["post_w"]
    top = p["shelf_h"] + p["post_h"]
    return (right - p["box_w"], top + 5, right + 40, top + 120)


TEMPLATE = Template("Unbox", VERSION, __doc__.split("\n")[0], RANGES, build, region)
