"""Loading and saving the original format: lossless on every shared file, clear errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from handmade import make_level
from virtualtools import LevelError, load_level
from virtualtools.world import Ball, Container, Level, Poly, save_level


def test_every_shared_level_round_trips_exactly(shared_levels, tmp_path):
    assert len(shared_levels) == 21
    for f in shared_levels:
        level = load_level(f)
        assert level.to_dict() == json.loads(f.read_text()), f.name
        out = tmp_path / f.name
        save_level(level, out)
        assert out.read_text() == f.read_text(), f"{f.name} is not byte-identical after a round trip"
        # Written from the parsed level, not the kept text: the writer alone reproduces the file.
        assert level.replace(name="x").to_json() == f.read_text(), f.name


def test_every_suite_level_round_trips_exactly(tmp_path):
    suite = sorted((Path(__file__).parents[2] / "src" / "virtualtools" / "levels" / "suite").glob("*.json"))
    assert len(suite) >= 30
    for f in suite:
        level = load_level(f)
        out = tmp_path / f.name
        save_level(level, out)
        assert out.read_bytes() == f.read_bytes(), f"{f.name} is not byte-identical after a round trip"
        assert level.replace(name="x").to_json() == f.read_text(), "an edit elsewhere keeps the layout"


def test_quirks_are_kept(tool_games):
    # Falling_v2 is not shared; Basic keeps int/float forms, FridgeMagnet targets the tool.
    fridge = load_level(tool_games / "levels" / "Fork" / "FridgeMagnet.json")
    assert fridge.gcond.obj == "PLACED" and fridge.gcond.targets == ("PLACED",)
    basic = load_level(tool_games / "levels" / "Original" / "Basic.json")
    assert isinstance(basic.objects["Goal"], Container) and basic.objects["Goal"].width == 10.0


def test_numbers_written_as_strings_are_read_and_written_back():
    d = {
        "type": "Ball",
        "color": "red",
        "density": "1",
        "position": ["100", 300],
        "radius": "15",
        "name": "x",
        "velocity": [0, 0],
    }
    level = make_level(
        {"Ball": d, "Goal": {"type": "Goal", "color": "green", "vertices": [[0, 0], [0, 10], [10, 10], [10, 0]]}},
        {"type": "SpecificInGoal", "goal": "Goal", "obj": "Ball", "duration": "3"},
    )
    ball = level.objects["Ball"]
    assert isinstance(ball, Ball) and ball.radius == 15.0 and ball.position == (100.0, 300.0) and ball.density == 1.0
    assert level.gcond.duration == 3.0
    back = level.to_dict()
    assert back["world"]["objects"]["Ball"] == d
    assert back["world"]["gcond"]["duration"] == "3"
    # An edit is written as a number; untouched fields keep their form.
    edited = level.with_object("Ball", ball.replace(radius=12.5))
    back = edited.to_dict()["world"]["objects"]["Ball"]
    assert back["radius"] == 12.5 and back["density"] == "1" and back["name"] == "x"
    assert level.objects["Ball"].radius == 15.0, "the original level is unchanged"


def test_new_levels_serialise_in_the_original_shape():
    level = make_level(
        {
            "Box": {
                "type": "Poly",
                "color": "blue",
                "density": 1,
                "vertices": [[100, 100], [100, 120], [120, 120], [120, 100]],
            }
        },
        None,
    )
    level = level.with_object(
        "Peg", Poly(name="Peg", color="black", density=0, vertices=[[0, 0], [0, 5], [5, 5], [5, 0]])
    )
    again = Level.from_dict(json.loads(level.to_json()))
    assert again.objects["Peg"].vertices == ((0.0, 0.0), (0.0, 5.0), (5.0, 5.0), (5.0, 0.0))
    assert again.to_dict()["world"]["objects"]["Peg"] == {
        "type": "Poly",
        "color": "black",
        "density": 0,
        "vertices": [[0, 0], [0, 5], [5, 5], [5, 0]],
    }
    assert list(again.to_dict()) == ["world", "tools", "toolNames", "sucText"]


def test_unknown_top_level_keys_are_kept():
    level = make_level({}, None).with_meta({"concept": "test"})
    assert Level.from_dict(level.to_dict()).extra == {"meta": {"concept": "test"}}
    assert level.meta == {"concept": "test"}


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda d: d["world"]["objects"]["Ball"].update(radius="big"), "world.objects.Ball.radius: expected a number"),
        (lambda d: d["world"]["objects"]["Ball"].pop("position"), "world.objects.Ball.position: missing"),
        (
            lambda d: d["world"]["objects"]["Ball"].update(type="Blob"),
            "world.objects.Ball.type: unknown object type 'Blob'",
        ),
        (  # counter-clockwise: the message says how to fix it
            lambda d: d["world"]["objects"]["Box"].update(vertices=[[0, 0], [10, 0], [10, 10], [0, 10]]),
            "world.objects.Box.vertices: a polygon must be convex and clockwise (y up); this one is "
            "counter-clockwise: list its vertices in the opposite order",
        ),
        (  # clockwise but concave
            lambda d: d["world"]["objects"]["Box"].update(vertices=[[0, 0], [0, 10], [5, 5], [10, 10], [10, 0]]),
            "this one is not convex: it turns the other way at vertex 2; split it into convex polygons",
        ),
        (  # a tool written as one polygon, without the list of polygons around it
            lambda d: d["tools"].update(obj1=[[0, 0], [0, 10], [10, 10], [10, 0]]),
            "tools.obj1: expected a list of polygons, got one polygon (a list of points): wrap it in one more "
            "pair of brackets",
        ),
        (lambda d: d["world"]["gcond"].update(obj="Nobody"), "world.gcond.obj: no object named 'Nobody'"),
        (lambda d: d["world"]["gcond"].update(type="InGoalSomehow"), "world.gcond.type: unknown goal condition"),
        (lambda d: d["tools"].update(obj1=[[[0, 0], [1], [2, 2]]]), "tools.obj1.0.1: expected a point [x, y]"),
        (lambda d: d.pop("tools"), "tools: missing"),
    ],
)
def test_malformed_files_name_the_file_and_field(tmp_path, edit, message):
    base = make_level(
        {
            "Ball": {"type": "Ball", "color": "red", "density": 1, "position": [100, 300], "radius": 15},
            "Box": {"type": "Poly", "color": "blue", "density": 1, "vertices": [[0, 0], [0, 10], [10, 10], [10, 0]]},
            "Goal": {"type": "Goal", "color": "green", "vertices": [[0, 0], [0, 10], [10, 10], [10, 0]]},
        },
        {"type": "SpecificInGoal", "goal": "Goal", "obj": "Ball", "duration": 2},
    ).to_dict()
    edit(base)
    f = tmp_path / "broken.json"
    f.write_text(json.dumps(base))
    with pytest.raises(LevelError) as err:
        load_level(f)
    assert str(f) in str(err.value) and message in str(err.value)


def test_not_json_and_missing_file(tmp_path):
    f = tmp_path / "bad.json"
    f.write_text("{not json")
    with pytest.raises(LevelError, match="not valid JSON"):
        load_level(f)
    with pytest.raises(LevelError, match="cannot read"):
        load_level(tmp_path / "nothing.json")


def test_edited_levels_are_new_levels_that_simulate_as_edited():
    from virtualtools import simulate

    level = make_level(
        {"Ball": {"type": "Ball", "color": "red", "density": 1, "position": [300, 300], "radius": 15}}, None
    )
    first = simulate(level, "obj1", (100, 100), path=False).final_state["Ball"]
    moved = level.with_object("Ball", level.objects["Ball"].replace(position=(200.0, 300.0)))
    assert simulate(moved, "obj1", (100, 100), path=False).final_state["Ball"][0] != first[0]
    assert simulate(level, "obj1", (100, 100), path=False).final_state["Ball"] == first
    more = moved.with_object("Ball2", Ball(name="Ball2", color="red", density=1, position=(400, 300), radius=10))
    assert "Ball2" in simulate(more, "obj1", (100, 100), path=False).final_state
    assert "Ball2" not in simulate(more.without_object("Ball2"), "obj1", (100, 100), path=False).final_state


def test_a_hand_laid_out_file_round_trips_byte_for_byte(tmp_path):
    src = Path(__file__).parents[2] / "docs" / "examples" / "drop.json"
    level = load_level(src)
    save_level(level, tmp_path / "out.json")
    assert (tmp_path / "out.json").read_bytes() == src.read_bytes()
    edited = level.with_object("Ball", level.objects["Ball"].replace(radius=14))
    assert load_level_text(edited.to_json())["world"]["objects"]["Ball"]["radius"] == 14


def load_level_text(text: str) -> dict:
    return json.loads(text)
