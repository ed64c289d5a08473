"""Small scenes for the agent tests (hand-made, fast to simulate)."""

from __future__ import annotations

from handmade import cup, make_level

BALL = {"type": "Ball", "color": "red", "density": 1, "radius": 15}
SHELF = {"type": "Poly", "color": "black", "density": 0, "vertices": [[250, 250], [250, 270], [350, 270], [350, 250]]}


def ball_on_shelf():
    """A ball resting on a shelf; the goal is the floor to its right: knock it off to the right."""
    return make_level(
        {
            "Shelf": SHELF,
            "Ball": {**BALL, "position": [300, 285]},
            "Goal": {"type": "Goal", "color": "green", "vertices": [[420, 1], [420, 40], [598, 40], [598, 1]]},
        },
        {"type": "SpecificInGoal", "goal": "Goal", "obj": "Ball", "duration": 1},
    )


def tool_into_cup():
    """The placed tool is the target: dropping it above the cup solves the level."""
    return make_level(
        {"Cup": cup(100, 400, 100), "Ball": {**BALL, "position": [500, 16]}},
        {"type": "SpecificInGoal", "goal": "Cup", "obj": "PLACED", "duration": 1},
    )


def sealed_ball():
    """A ball shut in a static box: nothing solves it (every run is unsolved)."""
    box = [[200, 200], [200, 210], [320, 210], [320, 200]]
    walls = {
        "BoxFloor": box,
        "BoxLeft": [[200, 200], [200, 330], [210, 330], [210, 200]],
        "BoxRight": [[310, 200], [310, 330], [320, 330], [320, 200]],
        "BoxTop": [[200, 320], [200, 330], [320, 330], [320, 320]],
    }
    objects = {n: {"type": "Poly", "color": "black", "density": 0, "vertices": v} for n, v in walls.items()}
    objects["Ball"] = {**BALL, "position": [260, 240]}
    objects["Goal"] = {"type": "Goal", "color": "green", "vertices": [[450, 1], [450, 40], [598, 40], [598, 1]]}
    return make_level(objects, {"type": "SpecificInGoal", "goal": "Goal", "obj": "Ball", "duration": 1})


def static_only():
    """No dynamic object at all: the object-based prior has nothing to work with."""
    return make_level(
        {"Goal": {"type": "Goal", "color": "green", "vertices": [[450, 1], [450, 40], [598, 40], [598, 1]]}},
        {"type": "SpecificInGoal", "goal": "Goal", "obj": "PLACED", "duration": 1},
    )
