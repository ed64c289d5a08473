"""The level renderer: a PNG of the right size, with black static objects and a green goal."""

from __future__ import annotations

import io

import matplotlib.image as mpimg
import numpy as np
import pytest
from matplotlib.figure import Figure

from handmade import cup
from virtualtools.render import draw_level, render_level
from virtualtools.world import Level


def _level() -> Level:
    return Level.from_dict(
        {
            "world": {
                "dims": [600, 600],
                "defaults": {"density": 1, "friction": 0.5, "elasticity": 0.5, "color": "black"},
                "objects": {
                    "Table": {
                        "type": "Poly",
                        "color": "black",
                        "density": 0,
                        "vertices": [[0, 0], [0, 200], [300, 200], [300, 0]],
                    },
                    "Goal": cup(330, 375, 100),
                    "Ball": {"type": "Ball", "color": "red", "density": 1, "position": [100, 215], "radius": 15},
                    "Box": {"type": "Poly", "vertices": [[450, 0], [450, 50], [500, 50], [500, 0]]},
                },
                "blocks": {"Blocker": {"color": "grey", "vertices": [[0, 400], [0, 600], [100, 600], [100, 400]]}},
                "gcond": {"type": "SpecificInGoal", "goal": "Goal", "obj": "Ball", "duration": 2},
            },
            "tools": {"obj1": [[[-20, -20], [-20, 20], [20, 20], [20, -20]]]},
        },
        name="Synthetic",
    )


def _pixel(img: np.ndarray, x: float, y: float, size: int = 300) -> np.ndarray:
    """The RGB pixel at world point (x, y) in a size x size rendering of a 600 x 600 world."""
    return img[int(size - 1 - y * size / 600), int(x * size / 600), :3]


@pytest.fixture
def image() -> np.ndarray:
    png = render_level(_level(), size=300)
    return mpimg.imread(io.BytesIO(png), format="png")


def test_png_has_the_requested_size(tmp_path):
    path = tmp_path / "level.png"
    data = render_level(_level(), path, size=240, title="Synthetic")
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert path.read_bytes() == data
    assert mpimg.imread(path).shape[:2] == (240, 240)


def test_static_object_is_dark_and_goal_is_green(image):
    r, g, b = _pixel(image, 150, 100)
    assert max(r, g, b) < 0.2, "the static table should be black"
    r, g, b = _pixel(image, 352, 50)
    assert g > r + 0.2 and g > b + 0.2, "the goal interior should be greenish"
    r, g, b = _pixel(image, 100, 215)
    assert r > 0.8 and g < 0.3, "the red target ball keeps its colour"


def test_default_dynamic_is_blue_block_grey_background_white(image):
    r, g, b = _pixel(image, 475, 25)
    assert b > 0.8 and r < 0.2, "a dynamic object without colour is blue"
    r, g, b = _pixel(image, 50, 500)
    assert 0.3 < r < 0.7 and abs(r - g) < 0.05, "blocked regions are grey"
    assert (_pixel(image, 500, 300) > 0.95).all(), "empty space is white"


def test_placement_and_state_move_things():
    png = render_level(_level(), size=300, placement=("obj1", (500, 300)), state={"Box": (200, 400, 0.0)})
    img = mpimg.imread(io.BytesIO(png), format="png")
    r, g, b = _pixel(img, 500, 300)
    assert b > 0.8 and r < 0.2, "the placed tool is drawn blue at its placement point"
    assert (_pixel(img, 475, 25) > 0.95).all(), "the moved box left its start"
    r, g, b = _pixel(img, 200, 400)
    assert b > 0.8 and r < 0.2, "and is drawn where the state puts its centroid"


def test_draw_level_sets_world_axes():
    fig = Figure()
    ax = fig.add_subplot()
    draw_level(ax, _level(), show_tools=True)
    assert ax.get_xlim() == (0, 600) and ax.get_ylim() == (0, 600)
    assert ax.get_xticks().size == 0 and ax.get_aspect() == 1.0


def test_unknown_tool_names_the_tools():
    with pytest.raises(KeyError, match="obj1"):
        render_level(_level(), placement=("obj9", (1, 1)))
