"""Towers (direct launching, after the paper's Towers A): a red ball tops a stack of blue
blocks on a pedestal; knock it (or the tower) over into the cup on the floor beside it."""

from __future__ import annotations

from ..build import DegenerateLevel, Scene, in_goal
from .base import Params, Template

VERSION = 1
RANGES = {
    "ped_x": (120, 260),  # pedestal left edge
    "ped_w": (60, 110),
    "ped_h": (100, 250),
    "blocks": (2, 4.99),  # blue blocks under the red one
    "block_h": (20, 35),
    "block_w": (30, 50),
    "gap": (15, 80),  # pedestal to cup
    "cup_w": (70, 120),
}


def build(p: Params, tools) -> object:
    s = Scene()
    x0, w, h = p["ped_x"], p["ped_w"], p["ped_h"]
    s.box("Pedestal", x0, 0, x0 + w, h)
    cx, bw, bh = x0 + w / 2, p["block_w"], p["block_h"]
    y = h
    for i in range(int(p["blocks"])):
        s.box(f"Block{i + 1}", cx - bw / 2, y, cx + bw / 2, y + bh, dynamic=True)
        y += bh
    s.ball("Target", cx, y + 13, 13)
    if y + 26 > 480:
        raise DegenerateLevel("tower-too-tall")
    c0 = x0 + w + p["gap"]
    c1 = c0 + p["cup_w"]
    if c1 > 585:
        raise DegenerateLevel("cup-outside-world")
    s.cup("Goal", c0, c1, 6, 70)
    return s.level(tools, in_goal("Goal", "Target"), "Get the red ball into the green cup")


def region(p: Params):
    cx = p["ped_x"] + p["ped_w"] / 2
    top = p["ped_h"] + int(p["blocks"]) * p["block_h"] + 26
    return (cx - 80, top + 5, cx + 10, top + 120)


TEMPLATE = Template("Towers", VERSION, __doc__.split("\n")[0], RANGES, build, region)
