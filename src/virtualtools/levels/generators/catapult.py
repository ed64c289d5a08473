"""Catapult (indirect launching and angular motion, after the paper's Catapult): a ball sits
at the low end of a lever on a fulcrum; drop something on the high end to fling the ball
over the wall into the cup."""

from __future__ import annotations

from ..build import DegenerateLevel, Scene, in_goal, rect
from .base import Params, Template

VERSION = 1
RANGES = {
    "fulcrum_x": (200, 300),
    "fulcrum_h": (30, 50),
    "lever_l": (200, 280),
    "ball_r": (11, 15),
    "wall_x": (330, 400),  # a low wall between the catapult and the cup
    "wall_h": (60, 120),
    "cup_w": (90, 140),
}


def build(p: Params, tools) -> object:
    s = Scene()
    fx, fh, half, r = p["fulcrum_x"], p["fulcrum_h"], p["lever_l"] / 2, p["ball_r"]
    s.poly("Fulcrum", [[fx - 20, 0], [fx, fh], [fx + 20, 0]])
    if fx - half < 20:
        raise DegenerateLevel("lever-hits-wall")
    # The lever lies level on the fulcrum tip; a lip at its left end holds the ball.
    s.compound("Lever", [rect(fx - half, fh, fx + half, fh + 8), rect(fx - half, fh + 8, fx - half + 6, fh + 16)])
    s.ball("Ball", fx - half + 6 + r + 1, fh + 8 + r, r)
    if fx + half > p["wall_x"] - 10:
        raise DegenerateLevel("lever-hits-wall")
    s.box("Wall", p["wall_x"], 0, p["wall_x"] + 15, p["wall_h"])
    c0 = p["wall_x"] + 25
    c1 = min(c0 + p["cup_w"], 590)
    s.cup("Goal", c0, c1, 6, 50)
    return s.level(tools, in_goal("Goal", "Ball"), "Get the red ball into the green cup")


def region(p: Params):
    fx, half = p["fulcrum_x"], p["lever_l"] / 2
    return (fx + 10, p["fulcrum_h"] + 60, fx + half, p["fulcrum_h"] + 300)


TEMPLATE = Template("Catapult", VERSION, __doc__.split("\n")[0], RANGES, build, region)
