"""Bridge (maintaining structure: bridge and gap, after the paper's Bridge and Gap): a ball
rolls down a ramp towards a gap; lay a tool across the gap so it rolls on to the goal."""

from __future__ import annotations

from ... import portable
from ..build import DegenerateLevel, Scene, clockwise, in_goal
from .base import Params, Template

VERSION = 1
RANGES = {
    "ramp_w": (120, 220),
    "ramp_h": (60, 140),
    "floor_h": (100, 220),
    "run": (10, 60),  # flat run between the ramp foot and the gap
    "gap_w": (40, 70),
    "ball_r": (10, 14),
}


def build(p: Params, tools) -> object:
    s = Scene()
    fh, rw, rh, r = p["floor_h"], p["ramp_w"], p["ramp_h"], p["ball_r"]
    g0 = rw + p["run"]
    g1 = g0 + p["gap_w"]
    if g1 > 460:
        raise DegenerateLevel("gap-too-far-right")
    s.box("LeftGround", 0, 0, g0, fh)
    s.poly("Ramp", clockwise([(0, fh), (0, fh + rh), (rw, fh)]))
    s.box("RightGround", g1, 0, 599, fh)
    s.goal("Goal", 520, fh, 598, fh + 50)
    ang = portable.atan2(rh, rw)
    bx = 25.0
    s.ball("Ball", bx, fh + rh * (1 - bx / rw) + r / portable.cos(ang) + 0.5, r)
    return s.level(tools, in_goal("Goal", "Ball", 1), "Get the red ball into the green area")


def region(p: Params):
    g0 = p["ramp_w"] + p["run"]
    return (g0 - 20, p["floor_h"] - 60, g0 + p["gap_w"] + 20, p["floor_h"] + 60)


TEMPLATE = Template("Bridge", VERSION, __doc__.split("\n")[0], RANGES, build, region)
