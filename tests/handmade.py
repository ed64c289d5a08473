"""Small hand-made levels that isolate one rule each (importable from every test)."""

from __future__ import annotations

import copy

from virtualtools.world import Level

WALLS = {
    "_LeftWall": {"type": "Poly", "color": "black", "density": 0, "vertices": [[-1, -1], [-1, 601], [1, 601], [1, -1]]},
    "_BottomWall": {
        "type": "Poly",
        "color": "black",
        "density": 0,
        "vertices": [[-1, -1], [-1, 1], [601, 1], [601, -1]],
    },
    "_RightWall": {
        "type": "Poly",
        "color": "black",
        "density": 0,
        "vertices": [[599, -1], [599, 601], [601, 601], [601, -1]],
    },
    "_TopWall": {
        "type": "Poly",
        "color": "black",
        "density": 0,
        "vertices": [[-1, 599], [-1, 601], [601, 601], [601, 599]],
    },
}
BOX = [[[-10, -10], [-10, 10], [10, 10], [10, -10]]]


def make_level(objects: dict, gcond: dict | None, tools: dict | None = None, blocks: dict | None = None) -> Level:
    """A level in the original format around ``objects`` (walls added)."""
    d = {
        "world": {
            "dims": [600, 600],
            "bts": 0.01,
            "gravity": 200,
            "defaults": {"density": 1, "friction": 0.5, "elasticity": 0.5, "color": "black", "bk_color": "white"},
            "objects": {**copy.deepcopy(WALLS), **objects},
            "blocks": blocks or {},
            "constraints": {},
            "gcond": gcond,
        },
        "tools": tools or {"obj1": BOX, "obj2": BOX, "obj3": BOX},
        "toolNames": ["obj1", "obj2", "obj3"],
        "sucText": "test",
    }
    return Level.from_dict(d, name="handmade")


def cup(x0: float, x1: float, top: float, width: float = 10) -> dict:
    return {
        "type": "Container",
        "color": "black",
        "density": 0,
        "points": [[x0, top], [x0, 5], [x1, 5], [x1, top]],
        "width": width,
        "innerColor": "green",
        "outerColor": "black",
    }
