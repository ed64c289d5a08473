"""Catapult (indirect launching and angular motion, after the paper's Catapult): a ball sits
at the low end of a lever on a fulcrum; drop something on the high end to fling the ball
over the wall into the cup.

Version 2: the wall stands a drawn distance beyond the lever's end (no draw is lost to a lever
that hits it), the cup reaches the right wall (where most flights land), the solution region
spans every height above the lever's high half (high drops are the ones that fling the ball far
enough), and a 25-placement prescreen rejects hopeless draws early."""

from __future__ import annotations

from ..build import DegenerateLevel, Scene, in_goal, rect
from .base import Params, Template

VERSION = 2
RANGES = {
    "fulcrum_x": (200, 300),
    "fulcrum_h": (30, 50),
    "lever_l": (200, 280),
    "ball_r": (11, 15),
    "wall_gap": (15, 60),  # lever end to the low wall between the catapult and the cup
    "wall_h": (60, 120),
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
    wx = fx + half + p["wall_gap"]
    s.box("Wall", wx, 0, wx + 15, p["wall_h"])
    c0 = wx + 25
    if c0 > 480:
        raise DegenerateLevel("cup-too-narrow")
    s.cup("Goal", c0, 590, 6, 50)
    return s.level(tools, in_goal("Goal", "Ball"), "Get the red ball into the green cup")


def region(p: Params):
    fx, half = p["fulcrum_x"], p["lever_l"] / 2
    return (fx + 10, p["fulcrum_h"] + 100, fx + half, 570)


TEMPLATE = Template("Catapult", VERSION, __doc__.split("\n")[0], RANGES, build, region, prescreen=25)
