"""Each way an invalid level used to load (or fail with a raw exception) now ends in a
LevelError that names the file, the field path, what was expected and what was found."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from handmade import make_level
from virtualtools import LevelError, load_level
from virtualtools.world import Ball, Level, Poly, simulate_no_action
from virtualtools.world.frozen import FrozenDict
from virtualtools.world.limits import MAX_DEPTH

SQUARE = [[0, 0], [0, 10], [10, 10], [10, 0]]
# Every turn of a pentagram is clockwise, yet it winds twice around its centre.
PENTAGRAM = [
    [round(300 + 50 * math.sin(4 * math.pi * k / 5), 6), round(300 + 50 * math.cos(4 * math.pi * k / 5), 6)]
    for k in range(5)
]


def base() -> dict:
    return make_level(
        {
            "Ball": {"type": "Ball", "color": "red", "density": 1, "position": [100, 300], "radius": 15},
            "Box": {"type": "Poly", "color": "blue", "density": 1, "vertices": SQUARE},
            "Goal": {"type": "Goal", "color": "green", "vertices": SQUARE},
        },
        {"type": "SpecificInGoal", "goal": "Goal", "obj": "Ball", "duration": 2},
    ).to_dict()


def refused(tmp_path, edit, *fragments: str) -> LevelError:
    d = base()
    edit(d)
    f = tmp_path / "level.json"
    f.write_text(json.dumps(d))
    with pytest.raises(LevelError) as err:
        load_level(f)
    text = str(err.value)
    assert str(f) in text, text
    for frag in fragments:
        assert frag in text, text
    return err.value


def objects(d: dict) -> dict:
    return d["world"]["objects"]


def test_the_pentagram_turns_clockwise_everywhere():
    xs = [complex(*p) for p in PENTAGRAM]
    turns = [((b - a).conjugate() * (c - b)).imag for a, b, c in zip(xs, xs[1:] + xs[:1], xs[2:] + xs[:2])]
    assert all(t < 0 for t in turns)


@pytest.mark.parametrize(
    ("edit", "fragments"),
    [
        # The reserved name of the placed tool.
        (lambda d: objects(d).update(PLACED=objects(d)["Box"]), ("world.objects.PLACED", "placed tool")),
        (lambda d: d["world"]["blocks"].update(PLACED={"vertices": SQUARE}), ("world.blocks.PLACED", "placed tool")),
        (lambda d: d["world"]["blocks"].update(Box={"vertices": SQUARE}), ("world.blocks.Box", "already an object")),
        # Self-intersecting polygons, tool pieces included.
        (lambda d: objects(d)["Box"].update(vertices=PENTAGRAM), ("world.objects.Box.vertices", "self-intersecting")),
        (lambda d: objects(d)["Goal"].update(vertices=PENTAGRAM), ("world.objects.Goal.vertices", "winds around 2")),
        (lambda d: d["world"]["blocks"].update(B={"vertices": PENTAGRAM}), ("world.blocks.B.vertices",)),
        (
            lambda d: d["tools"].update(obj2=[[[x - 300, y - 300] for x, y in PENTAGRAM]]),
            ("tools.obj2.0", "self-intersecting"),
        ),
        (
            lambda d: objects(d).update(C={"type": "Compound", "density": 1, "polys": [SQUARE, PENTAGRAM]}),
            ("world.objects.C.polys.1", "self-intersecting"),
        ),
        (lambda d: objects(d)["Box"].update(vertices=[[0, 0], [0, 10], [0, 10], [10, 0]]), ("coincide",)),
        (lambda d: objects(d)["Box"].update(vertices=[[0, 0], [0, 10], [0, 5]]), ("doubles back",)),
        # Materials.
        (lambda d: objects(d)["Box"].update(friction=-0.5), ("world.objects.Box.friction", "[0, 10]", "-0.5")),
        (lambda d: objects(d)["Box"].update(elasticity=-1), ("world.objects.Box.elasticity", "-1")),
        (lambda d: objects(d)["Box"].update(elasticity=3), ("world.objects.Box.elasticity", "3")),
        (lambda d: objects(d)["Ball"].update(density=-1), ("world.objects.Ball.density", "0 (static)", "-1")),
        (lambda d: objects(d)["Ball"].update(density=1e-300), ("world.objects.Ball.density",)),
        (lambda d: d["world"]["defaults"].update(density=-2), ("world.defaults.density",)),
        # Magnitudes.
        (lambda d: objects(d)["Ball"].update(position=[1e9, 300]), ("world.objects.Ball.position", "1000000000.0")),
        (lambda d: objects(d)["Box"].update(vertices=[[0, 0], [0, 1e7], [1e7, 1e7], [1e7, 0]]), ("vertices.1",)),
        (lambda d: objects(d)["Ball"].update(velocity=[1e8, 0]), ("world.objects.Ball.velocity", "MAX_SPEED")),
        (lambda d: objects(d)["Ball"].update(radius=5000), ("world.objects.Ball.radius", "world size")),
        (lambda d: d["world"].update(gravity=1e12), ("world.gravity", "1e+12")),
        (lambda d: d["tools"].update(obj1=[[[0, 0], [0, 1e5], [1, 1e5], [1, 0]]]), ("tools.obj1.0.1",)),
        # Types of the world's own fields (TypeError, IndexError or silence before).
        (lambda d: d["world"].update(dims=600), ("world.dims", "[width, height]", "600")),
        (lambda d: d["world"].update(dims=[600]), ("world.dims", "[600]")),
        (lambda d: d["world"].update(dims=[600, 0]), ("world.dims.1",)),
        (lambda d: d.update(toolNames=5), ("toolNames", "5")),
        (lambda d: d.update(toolNames=["obj1", "obj2"]), ("toolNames", "once")),
        (lambda d: d.update(sucText=7), ("sucText", "expected a string")),
        (lambda d: d["world"].update(blocks=[]), ("world.blocks", "expected an object")),
        (lambda d: d["world"].update(constraints=[]), ("world.constraints",)),
        (lambda d: d["world"].update(bts=0), ("world.bts",)),
        (lambda d: d["world"]["defaults"].update(friction="lots"), ("world.defaults.friction", "'lots'")),
        # Goal fields and references.
        (lambda d: d["world"]["gcond"].update(goal=5), ("world.gcond.goal", "expected a string")),
        (lambda d: d["world"]["gcond"].update(goal="Nowhere"), ("world.gcond.goal", "'Nowhere'")),
        (lambda d: d["world"]["gcond"].update(duration=-1), ("world.gcond.duration",)),
        (lambda d: d["world"]["gcond"].update(duration="soon"), ("world.gcond.duration", "'soon'")),
        (
            lambda d: d["world"].update(gcond={"type": "ManyInGoal", "goal": "Goal", "objlist": "Ball"}),
            ("world.gcond.objlist", "list of object names"),
        ),
        (
            lambda d: d["world"].update(gcond={"type": "ManyInGoal", "goal": "Goal", "objlist": ["Ball", "Ghost"]}),
            ("world.gcond.objlist.1", "'Ghost'"),
        ),
        (
            lambda d: d["world"].update(gcond={"type": "AnyInGoal", "goal": "Goal", "exclusions": ["Ghost"]}),
            ("world.gcond.exclusions.0", "'Ghost'"),
        ),
        (lambda d: d["world"]["gcond"].update(goal="Box"), ("world.gcond.goal", "needs a Goal or Container")),
        # Numbers as strings: JSON's number syntax only; a string is not a point.
        (lambda d: objects(d)["Ball"].update(position="12"), ("world.objects.Ball.position", "'12'")),
        (lambda d: objects(d)["Ball"].update(radius="1_5"), ("world.objects.Ball.radius", "'1_5'")),
        (lambda d: objects(d)["Ball"].update(radius="nan"), ("world.objects.Ball.radius", "'nan'")),
        (lambda d: objects(d)["Ball"].update(radius=True), ("world.objects.Ball.radius", "bool")),
        (lambda d: objects(d)["Ball"].update(radius=10**400), ("world.objects.Ball.radius", "finite")),
        # Containers whose walls chipmunk-js would refuse.
        (
            lambda d: objects(d).update(
                Cup={
                    "type": "Container",
                    "density": 0,
                    "points": [[100, 100], [100, 50], [101, 50], [101, 100]],
                    "width": 10,
                }
            ),
            ("world.objects.Cup.points", "wall"),
        ),
        (
            lambda d: objects(d).update(
                Cup={"type": "Container", "points": [[100, 100], [150, 50], [100, 50], [150, 100]], "width": 4}
            ),
            ("world.objects.Cup.points", "sensor"),
        ),
    ],
)
def test_invalid_levels_are_refused_with_the_field_named(tmp_path, edit, fragments):
    refused(tmp_path, edit, *fragments)


def test_density_zero_is_static_and_a_goal_density_is_ignored(tmp_path):
    d = base()
    objects(d)["Box"]["density"] = 0
    objects(d)["Goal"]["density"] = 0
    level = Level.from_dict(d)
    assert not level.objects["Box"].is_dynamic() and "Box" not in level.dynamic_objects()


def test_numbers_written_as_strings_in_the_original_files_still_load():
    d = base()
    objects(d)["Ball"].update(density="1", radius="15", position=["100", "300.5"])
    d["world"]["gcond"]["duration"] = "3"
    level = Level.from_dict(d)
    assert level.objects["Ball"].position == (100.0, 300.5) and level.gcond.duration == 3.0


def test_a_level_without_objects_or_goal_is_a_level_error_not_a_js_error():
    d = {"world": {"objects": {}, "gcond": None}, "tools": {"obj1": [SQUARE]}}
    with pytest.raises(LevelError, match="at least one static object"):
        Level.from_dict(d)
    d["world"]["objects"]["Ball"] = {"type": "Ball", "density": 1, "position": [300, 300], "radius": 10}
    with pytest.raises(LevelError, match="at least one static object"):
        Level.from_dict(d)
    d["world"]["blocks"] = {"NoDrop": {"vertices": SQUARE}}
    assert simulate_no_action(Level.from_dict(d), max_time=1).success is False
    with pytest.raises(LevelError, match="at least one tool"):
        Level.from_dict({"world": {"objects": {"Goal": {"type": "Goal", "vertices": SQUARE}}}, "tools": {}})


def test_text_that_is_not_utf8_is_a_level_error(tmp_path):
    f = tmp_path / "latin1.json"
    d = base()
    d["sucText"] = "Mettez la balle rouge dans le but vert — très bien"
    f.write_bytes(json.dumps(d, ensure_ascii=False).encode("latin-1", errors="replace"))
    with pytest.raises(LevelError, match="not UTF-8") as err:
        load_level(f)
    assert str(f) in str(err.value)
    f.write_text(json.dumps(d, ensure_ascii=False), encoding="utf-8")
    assert load_level(f).suc_text == d["sucText"]
    assert load_level(f).to_json() == f.read_text(encoding="utf-8")


def test_deep_nesting_is_a_level_error(tmp_path):
    f = tmp_path / "deep.json"
    f.write_text('{"world": ' + "[" * 100_000 + "]" * 100_000 + "}")
    with pytest.raises(LevelError, match="nested"):
        load_level(f)
    d = base()
    deep: list = []
    for _ in range(MAX_DEPTH + 5):
        deep = [deep]
    d["meta"] = {"x": deep}
    with pytest.raises(LevelError, match="nested more than"):
        Level.from_dict(d)


def test_nan_infinity_and_overlong_integers_in_a_file_are_level_errors(tmp_path):
    f = tmp_path / "nan.json"
    for literal in ("NaN", "Infinity", "-Infinity", "1" * 5000):
        text = json.dumps(base()).replace('"radius": 15', f'"radius": {literal}')
        f.write_text(text)
        with pytest.raises(LevelError) as err:
            load_level(f)
        assert str(f) in str(err.value)
    d = base()
    d["meta"] = {"score": float("nan")}
    with pytest.raises(LevelError, match="meta.score: expected a finite number"):
        Level.from_dict(d)


def test_every_error_in_code_names_the_field():
    level = Level.from_dict(base())
    with pytest.raises(LevelError, match=r"world\.objects\.Ball: .*placed tool|world\.gcond\.obj: no object"):
        level.without_object("Ball")
    with pytest.raises(LevelError, match="world.objects.PLACED"):
        level.with_object("PLACED", level.objects["Box"])
    with pytest.raises(LevelError, match="radius: expected a positive number of px"):
        level.objects["Ball"].replace(radius=-1)
    with pytest.raises(LevelError, match="vertices: a polygon must be convex and clockwise"):
        Poly(name="P", density=1, vertices=PENTAGRAM)


# ----- levels as values ---------------------------------------------------------------------
def test_levels_and_their_parts_cannot_be_changed_in_place():
    level = Level.from_dict(base())
    with pytest.raises(AttributeError):
        level.name = "x"  # type: ignore[misc]
    with pytest.raises(AttributeError):
        level.objects["Ball"].radius = 3  # type: ignore[misc]
    with pytest.raises(TypeError, match="immutable"):
        level.objects["Peg"] = level.objects["Box"]  # type: ignore[index]
    with pytest.raises(TypeError, match="immutable"):
        level.world.defaults["density"] = 0  # type: ignore[index]
    edited = level.to_dict()
    edited["world"]["objects"]["Ball"]["position"][0] = 200
    assert level.objects["Ball"].position == (100.0, 300.0), "to_dict is a fresh copy"


def test_edits_return_new_levels_and_keep_the_order():
    level = Level.from_dict(base())
    moved = level.with_object("Ball", level.objects["Ball"].replace(position=(200, 300)))
    assert list(moved.objects) == list(level.objects) and moved.objects["Ball"].position == (200.0, 300.0)
    assert level.objects["Ball"].position == (100.0, 300.0)
    peg = moved.with_object("Peg", {"type": "Poly", "density": 0, "vertices": SQUARE})
    assert list(peg.objects)[-1] == "Peg" and isinstance(peg.objects["Peg"], Poly)
    assert peg.without_object("Peg") == moved
    tooled = level.with_tool("obj4", [SQUARE]).without_tool("obj1")
    assert tooled.tool_order == ["obj2", "obj3", "obj4"]
    assert level.with_world(gravity=100).world.gravity == 100.0
    assert level.with_goal(None).gcond is None
    blocked = level.with_block("NoDrop", {"color": "grey", "vertices": SQUARE})
    assert blocked.without_block("NoDrop") == level
    assert level.replace(name="other") == level and level.replace(name="other").name == "other"
    with pytest.raises(TypeError, match="unknown fields"):
        level.replace(raw={})


def test_the_content_hash_is_the_physics_only():
    level = Level.from_dict(base())
    key, payload = level.engine_payload()
    assert level.content_hash() == key and level.engine_payload()[0] is key
    assert level.with_meta({"certified": [1, 2, 3]}).content_hash() == key
    assert level.replace(suc_text="other", name="x").content_hash() == key
    recoloured = level.with_object("Box", level.objects["Box"].replace(color="purple"))
    assert recoloured.content_hash() == key and recoloured != level
    # Materials written out or left to the defaults are the same physics.
    assert level.with_object("Box", level.objects["Box"].replace(friction=0.5)).content_hash() == key
    assert level.with_object("Box", level.objects["Box"].replace(friction=0.4)).content_hash() != key
    # Object order matters to the engine, so it matters to the key.
    names = list(level.objects)
    reordered = level.replace(objects={n: level.objects[n] for n in [*names[1:], names[0]]})
    assert reordered.content_hash() != key
    assert "meta" not in payload and "sucText" not in payload and "color" not in payload["world"]["objects"]["Box"]
    assert isinstance(payload, FrozenDict)
    assert hash(level) == hash(Level.from_dict(base()))


def test_the_content_hash_is_the_same_in_another_process(tool_games):
    path = tool_games / "levels" / "Original" / "Basic.json"
    here = load_level(path).content_hash()
    code = f"from virtualtools import load_level; print(load_level({str(path)!r}).content_hash())"
    there = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert here == there


def test_levels_pickle_and_compare_by_value():
    import pickle

    level = Level.from_dict(base()).with_meta({"a": [1, {"b": 2}]})
    again = pickle.loads(pickle.dumps(level))
    assert again == level and again.content_hash() == level.content_hash() and again.meta == {"a": [1, {"b": 2}]}
    assert again.to_json() == level.to_json()


def test_records_built_in_code_are_normalised_and_checked():
    ball = Ball(name="B", density=1, position=[10, "20"], radius=5)
    assert ball.position == (10.0, 20.0)
    with pytest.raises(LevelError, match="position"):
        Ball(name="B", position=[1, 2, 3], radius=5)


def test_dynamic_bodies_always_have_a_positive_mass_and_moment(tmp_path):
    # A zero-length dynamic segment used to end in chipmunk's "Moment of Inertia must be positive".
    seg = {"type": "Segment", "density": 1, "p1": [300, 300], "p2": [300, 300], "width": 4}
    refused(tmp_path, lambda d: objects(d).update(S=seg), "world.objects.S", "ends at least")
    refused(tmp_path, lambda d: objects(d)["Ball"].update(radius=1e-300), "world.objects.Ball.radius", "[0.001")
    tiny = [[0, 0], [0, 1e-100], [1e-100, 1e-100], [1e-100, 0]]
    refused(tmp_path, lambda d: objects(d)["Box"].update(vertices=tiny), "world.objects.Box.vertices", "MIN_AREA")
    static = Level.from_dict(base()).with_object("S", {**seg, "density": 0})
    assert simulate_no_action(static, max_time=1).legal
