"""Table (maintaining structure: support, after the paper's Table A): a ball rolls down a ramp
towards a table top that only rests on a ledge at one end; prop it up so the ball rolls across
to the cup."""

from __future__ import annotations

from ... import portable
from ..build import DegenerateLevel, Scene, clockwise, in_goal
from .base import Params, Template

VERSION = 1
RANGES = {
    "ramp_w": (120, 200),
    "ramp_h": (60, 120),
    "floor_h": (120, 200),  # height of the ramp foot and of the far platform
    "table_l": (110, 170),
    "pit_depth": (45, 75),  # the table top's drop if it falls
    "ball_r": (10, 14),
}


def build(p: Params, tools) -> object:
    s = Scene()
    fh, rw, rh, r = p["floor_h"], p["ramp_w"], p["ramp_h"], p["ball_r"]
    s.box("Ledge", 0, 0, rw + 20, fh)
    s.poly("Ramp", clockwise([(0, fh), (0, fh + rh), (rw, fh)]))
    t0, t1 = rw + 20 - 10, rw + 20 + p["table_l"]
    pit = fh - p["pit_depth"]
    if pit < 20:
        raise DegenerateLevel("pit-too-shallow")
    s.box("PitFloor", rw + 20, 0, t1 + 20, pit)
    s.box("TableTop", t0, fh, t1, fh + 10, dynamic=True)
    s.box("Platform", t1 + 20, 0, 599, fh)
    c0 = t1 + 60
    if c0 + 60 > 590:
        raise DegenerateLevel("cup-outside-world")
    s.goal("Goal", c0, fh, 598, fh + 40)
    # The ball starts on the slope, just touching it: it rolls as soon as the run starts.

    ang = portable.atan2(rh, rw)
    bx = 30.0
    by = fh + rh * (1 - bx / rw) + r / portable.cos(ang)
    s.ball("Ball", bx, by + 0.5, r)
    return s.level(tools, in_goal("Goal", "Ball"), "Get the red ball into the green area")


def region(p: Params):
    x0 = p["ramp_w"] + 20
    return (x0 + 10, p["floor_h"] - p["pit_depth"] + 5, x0 + p["table_l"] + 10, p["floor_h"] - 5)


TEMPLATE = Template("Table", VERSION, __doc__.split("\n")[0], RANGES, build, region)
