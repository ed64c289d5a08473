"""The bundled suite's designs: each level is one of our templates at hand-picked parameters
with a hand-picked tool set, sometimes with a small edit (a lid, a no-placement zone, a missing
domino, a moving cup). ``python -m virtualtools.levels.write_suite`` certifies them and writes
``suite/*.json``; the JSON files are what ships and what the tests check."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from ..world import Level
from .build import rect
from .generators import basic, bridge, delivery, dominoes, shafts, topple, towers, unbox
from .tools import POOL, transform


@dataclass(frozen=True)
class Design:
    name: str
    module: Any  # the template module whose build() lays the scene out
    params: dict[str, float]
    tools: tuple[tuple[str, int, float], ...]  # (pool shape, quarter turns, scale) for obj1..obj3
    category: str
    concept: str
    pair: str | None = None
    edit: Callable[[dict], None] | None = None
    build_kw: dict[str, Any] = field(default_factory=dict)

    def level(self) -> Level:
        tools = {f"obj{i + 1}": transform(POOL[n], quarter_turns=q, scale=s) for i, (n, q, s) in enumerate(self.tools)}
        lv = self.module.build(self.params, tools, **self.build_kw)
        d = lv.to_dict()
        if self.edit:
            self.edit(d)
        return Level.from_dict(d, name=self.name)


def add_block(name: str, *box: float) -> Callable[[dict], None]:
    def edit(d: dict) -> None:
        d["world"]["blocks"][name] = {"color": "grey", "vertices": rect(*box)}

    return edit


def remove(*names: str) -> Callable[[dict], None]:
    def edit(d: dict) -> None:
        for n in names:
            del d["world"]["objects"][n]

    return edit


def moving_cup(d: dict) -> None:
    """Make the goal cup dynamic (a moving goal), drawn blue like every dynamic object."""
    cup = d["world"]["objects"]["Goal"]
    cup.update(density=1, color="blue", outerColor="blue")


def touch_pad(x0: float, x1: float, h: float) -> Callable[[dict], None]:
    """Replace the cup by a green pad on the floor that the ball must touch (SpecificTouch)."""

    def edit(d: dict) -> None:
        objs = d["world"]["objects"]
        del objs["Goal"]
        objs["Pad"] = {"type": "Poly", "color": "green", "density": 0, "vertices": rect(x0, 1, x1, h)}
        d["world"]["gcond"] = {"type": "SpecificTouch", "goal": "Pad", "obj": "Ball", "duration": 0}
        d["sucText"] = "Make the red ball touch the green pad"

    return edit


DL, IL, DS, MS, TA = (
    "direct launching",
    "indirect launching",
    "destroying structure",
    "maintaining structure",
    "tipping",
)
T1 = (("slab", 0, 1.0), ("disc", 0, 1.0), ("post", 0, 1.0))
T2 = (("wedge", 0, 1.0), ("block", 0, 1.0), ("long_bar", 0, 1.0))
T3 = (("ell", 0, 1.0), ("hexagon", 0, 1.0), ("brick", 1, 1.0))
T4 = (("big_disc", 0, 1.0), ("tee", 2, 1.0), ("spike", 0, 1.0))
T5 = (("kite", 0, 1.0), ("stair", 0, 1.0), ("slab", 1, 0.9))

BASIC = dict(table_w=260, table_h=220, ball_r=15, ball_from_edge=70, gap=40, cup_w=90)
SHAFTS = dict(
    left_w=140, left_h=330, shaft_w=52, middle_w=170, right_h=300, ball_r=14, ball_in_l=40, ball_in_r=35, tunnel_h=50
)
TOWERS = dict(ped_x=180, ped_w=90, ped_h=180, blocks=3, block_h=28, block_w=40, gap=40, cup_w=100)
UNBOX = dict(shelf_w=260, shelf_h=220, box_w=70, post_h=70, post_w=16, ball_r=13, gap=30, cup_w=100)
BRIDGE = dict(ramp_w=170, ramp_h=100, floor_h=160, run=30, gap_w=55, ball_r=12)
DOMINOES = dict(shelf_w=360, shelf_h=160, count=5, dom_h=60, spacing=32, ball_r=13, cup_w=100)
TOPPLE = dict(col_x=180, col_w=40, col_h=220, ball_r=13, gap=50, cup_w=100, cup_h=60)
DELIVERY = dict(slope_x0=60, slope_w=220, slope_top=320, slope_foot=120, cup_w=80, cup_h=50)


def _p(base: dict, **kw: float) -> dict:
    return {**base, **kw}


DESIGNS: list[Design] = [
    Design("Nudge_A", basic, BASIC, T1, DL, "knock the ball off the table edge into the cup below"),
    Design(
        "Nudge_B",
        basic,
        _p(BASIC, gap=65, cup_w=70),
        T1,
        DL,
        "the cup sits farther out: the ball needs a real launch, not a nudge",
        "Nudge_A",
    ),
    Design(
        "Ledge",
        basic,
        _p(BASIC, table_w=200, table_h=300, ball_from_edge=40, gap=60),
        T3,
        DL,
        "a high ledge: drop a tool beside the ball to knock it off",
        "Ledge_B",
    ),
    Design(
        "TouchPad",
        basic,
        BASIC,
        T2,
        DL,
        "knock the ball off so it rolls into the green pad (touch goal)",
        edit=touch_pad(290, 360, 16),
    ),
    Design(
        "CupCart",
        basic,
        _p(BASIC, gap=60),
        T4,
        DL,
        "the cup is itself movable: land the ball in a moving goal",
        edit=moving_cup,
    ),
    Design(
        "TwinShafts_A",
        shafts,
        SHAFTS,
        T1,
        DL,
        "push either ball down its shaft into the shared tunnel (any of two targets)",
        "TwinShafts_B",
    ),
    Design(
        "TwinShafts_B",
        shafts,
        SHAFTS,
        T1,
        DL,
        "the left shaft is capped: only the right ball can go down",
        "TwinShafts_A",
        build_kw={"lid": True},
    ),
    Design(
        "WideShafts",
        shafts,
        _p(SHAFTS, shaft_w=58, middle_w=200, left_h=280, right_h=360),
        T5,
        DL,
        "two shafts at different heights; either ball will do",
    ),
    Design("Tower_A", towers, TOWERS, T2, DL, "knock the ball off the top of a block tower into the cup"),
    Design("Unbox_A", unbox, UNBOX, T2, DS, "tip the right post off the shelf to free the ball"),
    Design(
        "Unbox_B",
        unbox,
        _p(UNBOX, post_h=80, post_w=18),
        T4,
        DS,
        "heavier, taller posts: tip the wall from its top",
        "Unbox_A",
    ),
    Design(
        "WideBox",
        unbox,
        _p(UNBOX, box_w=85, shelf_w=300, cup_w=110),
        T5,
        DS,
        "a wide box: remove its right wall so the ball rolls out",
    ),
    Design(
        "Bridge_A", bridge, BRIDGE, T2, MS, "lay a tool across the gap so the rolling ball reaches the goal", "Bridge_B"
    ),
    Design(
        "Bridge_B",
        bridge,
        _p(BRIDGE, gap_w=60),
        T2,
        MS,
        "a wider gap: drops that fill the narrow one now often fall through",
        "Bridge_A",
    ),
    Design(
        "LowBridge",
        bridge,
        _p(BRIDGE, floor_h=110, ramp_h=130, gap_w=45),
        T4,
        MS,
        "a fast ball over a narrow gap: fill the gap",
        "LowBridge_B",
    ),
    Design(
        "Dominoes_A",
        dominoes,
        DOMINOES,
        T1,
        IL,
        "topple the first domino so the chain pushes the ball off the shelf",
        "Dominoes_B",
    ),
    Design(
        "Dominoes_B",
        dominoes,
        DOMINOES,
        T1,
        IL,
        "two dominoes are missing: the chain breaks, start it nearer the ball",
        "Dominoes_A",
        edit=remove("Domino2", "Domino3"),
    ),
    Design(
        "ShortChain",
        dominoes,
        _p(DOMINOES, count=3, dom_h=50, shelf_w=320),
        T3,
        IL,
        "a short chain of dominoes launches the ball",
    ),
    Design("Topple_A", topple, TOPPLE, T1, TA, "tip the ball off its column into the cup", "Topple_B"),
    Design(
        "Topple_B",
        topple,
        TOPPLE,
        T1,
        TA,
        "nothing may be placed over the ball: push the column over instead",
        "Topple_A",
        edit=add_block("NoDrop", 188, 262, 212, 598),
    ),
    Design(
        "TallColumn",
        topple,
        _p(TOPPLE, col_h=290, col_w=34, gap=30),
        T5,
        TA,
        "a tall thin column: tip it so the ball falls in the cup",
    ),
    Design(
        "ColumnCart",
        topple,
        _p(TOPPLE, gap=40),
        T3,
        TA,
        "tip the ball into a movable cup (moving goal)",
        edit=moving_cup,
    ),
    Design(
        "Delivery_A",
        delivery,
        DELIVERY,
        T4,
        MS,
        "slide the tool itself down the slope into the cup (the tool is the target)",
        "Delivery_B",
    ),
    Design(
        "Delivery_B",
        delivery,
        _p(DELIVERY, cup_w=60),
        T4,
        MS,
        "a narrow cup: only a tool that stays upright lands in it",
        "Delivery_A",
    ),
    Design(
        "SteepDelivery",
        delivery,
        _p(DELIVERY, slope_top=380, slope_foot=100, slope_w=200),
        T1,
        MS,
        "a steep slope: deliver the tool into the cup",
    ),
    Design(
        "HighShafts",
        shafts,
        _p(SHAFTS, left_h=380, right_h=380, middle_w=150, ball_in_l=30),
        T3,
        DL,
        "two balls high above their shafts; either will do",
    ),
    Design(
        "NarrowShafts", shafts, _p(SHAFTS, shaft_w=46, ball_r=12, left_w=170), T2, DL, "narrow shafts: push a ball in"
    ),
    Design(
        "FarBall",
        basic,
        _p(BASIC, ball_from_edge=110, table_w=300),
        T5,
        DL,
        "a ball far from the edge needs a long push",
    ),
    Design(
        "BigBox",
        unbox,
        _p(UNBOX, box_w=60, post_h=60, shelf_h=260, gap=10),
        T4,
        DS,
        "knock the box's right wall off the shelf",
    ),
    Design(
        "LongChain",
        dominoes,
        _p(DOMINOES, count=6, spacing=28, shelf_w=400),
        T2,
        IL,
        "a long chain of dominoes pushes the ball off",
    ),
    Design(
        "SlimBridge",
        bridge,
        _p(BRIDGE, gap_w=50, ramp_h=80),
        T1,
        MS,
        "bridge a narrow gap so the ball rolls on to the goal",
    ),
    Design(
        "LowDelivery",
        delivery,
        _p(DELIVERY, slope_top=280, cup_w=70),
        T2,
        MS,
        "slide a tool down a gentle slope into the cup",
    ),
    Design(
        "DominoShelf",
        dominoes,
        _p(DOMINOES, count=4, spacing=35, shelf_h=200),
        T4,
        IL,
        "four dominoes in a row launch the ball",
    ),
    Design(
        "LowLedge",
        basic,
        _p(BASIC, table_h=160, gap=30, ball_from_edge=50),
        T2,
        DL,
        "a low table: knock the ball into the cup",
    ),
    Design(
        "LowBridge_B",
        bridge,
        _p(BRIDGE, floor_h=110, ramp_h=130, gap_w=62),
        T4,
        MS,
        "the gap is wider: only the long tool still spans it",
        "LowBridge",
    ),
    Design(
        "Ledge_B",
        basic,
        _p(BASIC, table_w=200, table_h=300, ball_from_edge=90, gap=60),
        T3,
        DL,
        "the ball sits far back on the high ledge: a drop beside it no longer pushes it off",
        "Ledge",
    ),
]
