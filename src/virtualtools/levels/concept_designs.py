"""Suite designs for the concepts no template covers on its own: support (prop up a tipping
table), prevention (stop a falling blue object from blocking the goal), unsupport (remove the
support that holds the ball up) and catapult (drop a tool on a lever to fling the ball).

Each scene is a ``build(params, tools)`` function like a template's; ``write_suite`` certifies
the designs here together with those in :mod:`.designs`.
"""

from __future__ import annotations

from types import SimpleNamespace

from .. import portable
from .build import DegenerateLevel, Scene, clockwise, in_goal
from .designs import DS, IL, MS, Design
from .generators import catapult

Params = dict[str, float]


def _slope_ball(s: Scene, x0: float, top: float, x1: float, foot: float, r: float, bx: float) -> None:
    """A red ball resting on the slope (x0, top)-(x1, foot), just touching it."""
    ang = portable.atan2(top - foot, x1 - x0)
    s.ball("Ball", bx, top - (top - foot) * (bx - x0) / (x1 - x0) + r / portable.cos(ang) + 0.5, r)


def prop_table(p: Params, tools) -> object:
    """Support: a ball rolls down a slope onto a blue table top that stands on one leg near its
    left end; unpropped, the top tips over and the ball never reaches the cup beyond it."""
    s = Scene()
    sw, top, th, r = p["slope_w"], p["slope_top"], p["table_y"], p["ball_r"]
    s.poly("Slope", clockwise([(1, 1), (1, top), (sw, th), (sw, 1)]))
    t0, t1 = sw + 2, sw + 2 + p["table_l"]
    s.box("Leg", t0 + 8, 1, t0 + 8 + p["leg_w"], th - 10)
    s.box("TableTop", t0, th - 10, t1, th, dynamic=True)
    c0 = t1 + p["gap"]
    c1 = c0 + p["cup_w"]
    if c1 > 592:
        raise DegenerateLevel("cup-outside-world")
    s.cup("Goal", c0, c1, 6, p["cup_h"])
    _slope_ball(s, 1, top, sw, th, r, 30)
    return s.level(tools, in_goal("Goal", "Ball"), "Get the red ball into the green cup")


def prevention(p: Params, tools) -> object:
    """Prevention: the red ball rolls down the left slope and drops into the pit whose floor is
    the goal, but a big blue ball rolls down the right slope first and plugs the pit; stop the
    blue ball in time."""
    s = Scene()
    x0, ltop, h, r = p["pit_x"], p["left_top"], p["pit_h"], p["ball_r"]
    x1 = x0 + p["pit_w"]
    s.poly("LeftSlope", clockwise([(1, 1), (1, ltop), (x0, h), (x0, 1)]))
    x2 = x1 + p["flat_w"]
    s.box("RightGround", x1, 1, x2, h)
    s.poly("RightSlope", clockwise([(x2, 1), (x2, h), (599, p["right_top"]), (599, 1)]))
    s.goal("Goal", x0, 1, x1, p["goal_h"])
    if p.get("no_drop"):  # grey: nothing may be placed over the red ball's slope
        s.block("NoDrop", 2, 2, x0 - 10, 598)
    br = p["blocker_r"]
    if 2 * br + 2 * r < p["pit_w"]:
        raise DegenerateLevel("pit-too-wide", "the red ball would fit beside the blue one")
    bx = 599 - br - p["blocker_in"]
    ang = portable.atan2(p["right_top"] - h, 599 - x2)
    by = h + (p["right_top"] - h) * (bx - x2) / (599 - x2) + br / portable.cos(ang) + 0.5
    s.ball("Blocker", bx, by, br, color="blue")
    _slope_ball(s, 1, ltop, x0, h, r, 30)
    return s.level(tools, in_goal("Goal", "Ball"), "Get the red ball into the green area")


def unsupport(p: Params, tools) -> object:
    """Unsupport (the suite's SlidingPost): the red ball sits on a blue board whose right end
    rests on a ledge and whose left end rests on a blue post; the post stands with its right
    part over the edge of its pedestal, so extra weight on the board's left end tips the post
    away, the board's end drops and the ball rolls off it into the cup."""
    s = Scene()
    lw, lh, r, w = p["ledge_w"], p["ledge_h"], p["ball_r"], p["prop_w"]
    s.box("Ledge", 599 - lw, 1, 599, lh)
    px = p["prop_x"]
    base = lh - p["prop_h"]
    if base < 20:
        raise DegenerateLevel("prop-too-tall")
    s.box("Pedestal", px - 4, 1, px + w * p["seat"], base)
    s.box("Prop", px, base, px + w, lh, dynamic=True, friction=p["prop_friction"])
    b0, b1 = px + w * p["cover"], 599 - lw + p["board_on"]
    s.box("Board", b0, lh, b1, lh + p["board_t"], dynamic=True)
    s.ball("Ball", b0 + p["ball_in"], lh + p["board_t"] + r, r)
    # The cup stands on the floor between the pedestal and the ledge, under the ball.
    c0, c1 = px + w * p["seat"] + p["gap"], 599 - lw - p["gap"]
    s.cup("Goal", c0, c1, 6, p["cup_h"])
    return s.level(tools, in_goal("Goal", "Ball"), "Get the red ball into the green cup")


PROP = SimpleNamespace(build=prop_table)
PREVENT = SimpleNamespace(build=prevention)
UNSUPPORT = SimpleNamespace(build=unsupport)

TABLE = dict(slope_w=170, slope_top=260, table_y=90, table_l=230, leg_w=16, gap=30, cup_w=130, cup_h=45, ball_r=12)
PREV = dict(
    flat_w=140,
    pit_x=260,
    pit_w=80,
    pit_h=90,
    goal_h=30,
    left_top=200,
    right_top=260,
    blocker_r=37,
    blocker_in=20,
    ball_r=12,
    no_drop=1,
)
UNSUP = dict(
    ledge_w=200,
    ledge_h=200,
    prop_x=200,
    prop_w=40,
    prop_h=90,
    seat=0.6,
    cover=0.75,
    prop_friction=0.1,
    board_on=60,
    board_t=8,
    ball_r=13,
    ball_in=60,
    gap=12,
    cup_h=50,
)
# The catapult template at our parameters, with a cup that reaches the right wall.
CAT = dict(fulcrum_x=240, fulcrum_h=40, lever_l=240, ball_r=13, wall_gap=20, wall_h=90)

CONCEPT_DESIGNS: list[Design] = [
    Design(
        "PropTable",
        PROP,
        TABLE,
        (("big_disc", 0, 1.0), ("hexagon", 0, 1.0), ("tee", 2, 1.0)),
        MS,
        "support: prop up the one-legged table top so the ball rolls across it into the cup",
    ),
    Design(
        "Blocker",
        PREVENT,
        PREV,
        (("block", 0, 1.0), ("disc", 0, 1.0), ("wedge", 0, 1.0)),
        MS,
        "prevention: hold back the big blue ball before it plugs the pit the red ball must reach",
    ),
    Design(
        "SlidingPost",
        UNSUPPORT,
        UNSUP,
        (("block", 0, 1.0), ("spike", 0, 1.0), ("slab", 0, 1.0)),
        DS,
        "unsupport: load the board so its slippery post slides off the pedestal and the ball drops into the cup",
    ),
    Design(
        "Flinger",
        catapult,
        CAT,
        (("big_disc", 0, 1.0), ("tee", 2, 1.0), ("spike", 0, 1.0)),
        IL,
        "catapult: drop a heavy tool on the lever's high end to fling the ball over the wall",
    ),
]

# The §2.1 concept each bundled level exercises (``meta.subconcept``); the tests check that
# every concept of §2.1 has at least one level.
SUBCONCEPTS = {
    "direct launching": (
        "Nudge_A",
        "Ledge",
        "Ledge_B",
        "TouchPad",
        "CupCart",
        "TwinShafts_A",
        "TwinShafts_B",
        "WideShafts",
        "Tower_A",
        "HighShafts",
        "NarrowShafts",
        "FarBall",
        "LowLedge",
    ),
    "indirect launching: chaining": ("Dominoes_A", "Dominoes_B", "ShortChain", "LongChain", "DominoShelf"),
    "indirect launching: catapult": ("Flinger",),
    "destroying structure: unbox": ("Unbox_A", "BigBox"),
    "destroying structure: unsupport": ("SlidingPost",),
    "maintaining structure: bridge": ("Bridge_A", "Bridge_B", "SlimBridge"),
    "maintaining structure: gap": ("LowBridge", "LowBridge_B"),
    "maintaining structure: support": ("PropTable",),
    "maintaining structure: prevention": ("Blocker",),
    "maintaining structure: delivery (the placed tool is the target)": ("Delivery_A", "Delivery_B"),
    "tipping and angular motion": ("TallColumn", "ColumnCart", "Flinger"),
}


def subconcepts(name: str) -> list[str]:
    return [c for c, names in SUBCONCEPTS.items() if name in names]
