"""Shafts (direct launching, after the paper's Shafts): two balls rest on pillars beside two
shafts that lead down into one goal tunnel; push either ball into its shaft (ManyInGoal).
``lid`` (suite only) covers the left shaft, so only the right ball can get in."""

from __future__ import annotations

from ..build import DegenerateLevel, Scene, many_in_goal
from .base import Params, Template

VERSION = 1
RANGES = {
    "left_w": (90, 180),  # left pillar width
    "left_h": (250, 400),
    "shaft_w": (45, 60),
    "middle_w": (120, 220),
    "right_h": (250, 400),
    "ball_r": (11, 16),
    "ball_in_l": (25, 60),  # ball centre to its pillar's shaft edge
    "ball_in_r": (25, 60),
    "tunnel_h": (45, 60),
}


def build(p: Params, tools, *, lid: bool = False) -> object:
    s = Scene()
    r, ws, th = p["ball_r"], p["shaft_w"], p["tunnel_h"]
    lx1 = p["left_w"]
    mx0, mx1 = lx1 + ws, lx1 + ws + p["middle_w"]
    rx0 = mx1 + ws
    if rx0 > 520:
        raise DegenerateLevel("right-pillar-outside-world")
    top = max(p["left_h"], p["right_h"]) - 40
    s.box("LeftPillar", 0, 0, lx1, p["left_h"])
    s.box("Middle", mx0, th, mx1, top)
    s.box("RightPillar", rx0, 0, 599, p["right_h"])
    if lid:
        s.box("Lid", lx1 - 2, p["left_h"] + 2 * r + 8, mx0 + 10, p["left_h"] + 2 * r + 16)
    s.goal("Goal", lx1 + 1, 1, rx0 - 1, th - 1)
    s.ball("BallL", lx1 - p["ball_in_l"], p["left_h"] + r, r)
    s.ball("BallR", rx0 + p["ball_in_r"], p["right_h"] + r, r)
    return s.level(tools, many_in_goal("Goal", ["BallL", "BallR"]), "Get a red ball into the green tunnel")


def region(p: Params):
    # Both areas directly above the balls, as the paper's Shafts region; the x range spans both.
    lo = p["left_w"] - p["ball_in_l"] - 60
    hi = p["left_w"] + 2 * p["shaft_w"] + p["middle_w"] + p["ball_in_r"] + 60
    y = min(p["left_h"], p["right_h"]) + 2 * p["ball_r"]
    return (lo, y + 5, min(hi, 595), y + 150)


TEMPLATE = Template("Shafts", VERSION, __doc__.split("\n")[0], RANGES, build, region)
