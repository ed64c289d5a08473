"""Each rule of ORIGINAL-SEMANTICS.md on a small hand-made level, run on the real engine."""

from __future__ import annotations

import math

import pytest

from handmade import cup, make_level
from virtualtools import IllegalReason, PlacementError, simulate
from virtualtools.world import check_placement, simulate_no_action
from virtualtools.world.simulate import describe

BALL = {"type": "Ball", "color": "red", "density": 1, "radius": 15}
TABLE = {"type": "Poly", "color": "black", "density": 0, "vertices": [[0, 0], [0, 200], [300, 200], [300, 0]]}


def _loop_time(steps: int) -> float:
    """The clock as the engine advances it, ``t += 0.1`` per step. Not ``sum()``: Python 3.12+
    sums floats with compensation and would give exactly 20.0."""
    t = 0.0
    for _ in range(steps):
        t += 0.1
    return t


TIMEOUT = _loop_time(200)  # 20.000000000000014, what the original reports for a time-out


def ball(x, y, **kw):
    return {**BALL, "position": [x, y], **kw}


def resting_in_cup(duration):
    return make_level(
        {"Cup": cup(400, 500, 100), "Ball": ball(450, 26)},
        {"type": "SpecificInGoal", "goal": "Cup", "obj": "Ball", "duration": duration},
    )


def test_goal_needs_the_full_duration_on_the_world_clock():
    level = resting_in_cup(2)
    # The ball is registered at the end of the first 0.1 s step; the hold is checked at 0.1 s
    # boundaries, so 1.9 s in the cup is not enough and 2.0 s is.
    short = simulate_no_action(level, max_time=2.0)
    assert not short.success
    out = simulate_no_action(level, max_time=5.0)
    assert out.success
    assert out.time - 0.1 >= 2.0 > out.time - 0.2
    one_nine = simulate_no_action(resting_in_cup(1.9), max_time=5.0)
    assert one_nine.success and one_nine.time < out.time


def test_leaving_the_goal_resets_the_timer():
    # A thin goal strip in mid-air: the ball falls through it (min distance 0) but never stays.
    level = make_level(
        {
            "Strip": {"type": "Goal", "color": "green", "vertices": [[200, 300], [200, 310], [400, 310], [400, 300]]},
            "Ball": ball(300, 450),
        },
        {"type": "SpecificInGoal", "goal": "Strip", "obj": "Ball", "duration": 1},
    )
    out = simulate_no_action(level, stop_early=False)
    assert out.min_distance == 0
    assert not out.success and out.time == TIMEOUT


def test_a_run_that_times_out_reports_the_original_time_and_step_count():
    level = make_level(
        {"Cup": cup(400, 500, 100), "Ball": ball(100, 300)},
        {"type": "SpecificInGoal", "goal": "Cup", "obj": "Ball", "duration": 1},
    )
    out = simulate_no_action(level, stop_early=False)
    assert out.time == 20.000000000000014 == TIMEOUT and out.steps == 200
    # Early stopping ends it sooner, with the same outcome and reported time.
    fast = simulate_no_action(level)
    assert fast.stopped_early and fast.steps < 200 and (fast.success, fast.time) == (out.success, out.time)


def test_world_step_is_eleven_substeps_of_10_ms():
    level = make_level({"Ball": ball(300, 500)}, None)
    out = simulate_no_action(level, max_time=0.3, path=True, stop_early=False)
    y = out.path.positions("Ball")[:, 1]
    # Chipmunk moves bodies before it accelerates them: after n sub-steps of dt the drop is
    # g dt^2 n (n - 1) / 2, so 11 sub-steps per world step give 1.1 px, 10 would give 0.9.
    assert y[1] == pytest.approx(500 - 200 * 0.01**2 * 11 * 10 / 2, abs=1e-9)
    assert y[2] == pytest.approx(500 - 200 * 0.01**2 * 22 * 21 / 2, abs=1e-9)
    assert out.path.times.tolist() == pytest.approx([0, 0.1, 0.2, 0.3])


def test_touching_is_illegal_a_hair_above_is_legal():
    level = make_level(
        {"Table": TABLE, "Cup": cup(400, 500, 100)},
        None,
        blocks={"NoGo": {"color": "grey", "vertices": [[100, 400], [100, 500], [200, 500], [200, 400]]}},
    )
    flush = check_placement(level, "obj1", (100, 210))
    assert not flush and flush.reason is IllegalReason.OVERLAP and flush.blocker == "Table"
    assert check_placement(level, "obj1", (100, 210.001)).legal
    assert check_placement(level, "obj1", (100, 209)).reason is IllegalReason.OVERLAP
    assert check_placement(level, "obj1", (450, 60)).reason is IllegalReason.GOAL
    assert check_placement(level, "obj1", (150, 450)).reason is IllegalReason.BLOCK
    assert check_placement(level, "obj1", (150, 389.999)).legal
    for outside in [(0, 300), (600, 300), (300, 0), (300, 600), (-5, 300)]:
        assert check_placement(level, "obj1", outside).reason is IllegalReason.OUTSIDE
    out = simulate(level, "obj1", (100, 210))
    assert not out.legal and not out.success and out.time is None and out.steps == 0


def test_bad_requests_are_refused_with_the_reason():
    level = make_level({"Table": TABLE}, None)
    with pytest.raises(PlacementError, match="no tool 'obj9'"):
        simulate(level, "obj9", (100, 300))
    with pytest.raises(PlacementError, match="two numbers"):
        simulate(level, "obj1", (100,))
    with pytest.raises(PlacementError, match="finite"):
        simulate(level, "obj1", (math.nan, 3))


def test_compound_moment_is_the_parallel_axis_sum():
    lshape = [[[0, 0], [0, 10], [40, 10], [40, 0]], [[0, 10], [0, 50], [10, 50], [10, 10]]]
    level = make_level({"Table": TABLE}, None, tools={"obj1": lshape, "obj2": lshape, "obj3": lshape})
    placed = next(b for b in describe(level, "obj1", (400, 300)) if b["name"] == "PLACED")
    pieces = [(400, 300, 440, 310), (400, 310, 410, 350)]
    areas = [(x1 - x0) * (y1 - y0) for x0, y0, x1, y1 in pieces]
    cx = sum(a * (x0 + x1) / 2 for a, (x0, _, x1, _) in zip(areas, pieces)) / sum(areas)
    cy = sum(a * (y0 + y1) / 2 for a, (_, y0, _, y1) in zip(areas, pieces)) / sum(areas)
    moment = sum(
        a * ((x1 - x0) ** 2 + (y1 - y0) ** 2) / 12 + a * (((x0 + x1) / 2 - cx) ** 2 + ((y0 + y1) / 2 - cy) ** 2)
        for a, (x0, y0, x1, y1) in zip(areas, pieces)
    )
    assert placed["mass"] == pytest.approx(sum(areas))
    assert placed["position"] == pytest.approx([cx, cy])
    assert placed["moment"] == pytest.approx(moment, rel=1e-12)


def test_container_walls_and_sensor_follow_the_worked_example():
    level = make_level(
        {"Goal": cup(330, 375, 100)},  # points [[330, 100], [330, 5], [375, 5], [375, 100]], width 10
        None,
    )
    shapes = next(b for b in describe(level) if b["name"] == "Goal")["shapes"]
    assert [s["verts"] for s in shapes if not s["sensor"]] == [
        [325, 100, 335, 100, 335, 10, 325, 0],
        [325, 0, 335, 10, 370, 10, 380, 0],
        [380, 0, 370, 10, 370, 100, 380, 100],
    ]
    (sensor,) = [s for s in shapes if s["sensor"]]
    assert sensor["verts"] == [375, 100, 375, 5, 330, 5, 330, 100]  # the point polygon, made clockwise


def test_container_sensor_registers_a_ball_inside_not_on_its_rim():
    inside = simulate_no_action(resting_in_cup(1), max_time=3)
    assert inside.success
    on_rim = make_level(
        {"Cup": cup(400, 500, 100), "Ball": ball(400, 120)},
        {"type": "SpecificInGoal", "goal": "Cup", "obj": "Ball", "duration": 1},
    )
    # Balanced on the rim's centre line the ball rolls off one way or the other; the test only
    # needs it not to count while it sits on top of the wall.
    out = simulate_no_action(on_rim, max_time=0.5, stop_early=False)
    assert not out.success


def test_specific_touch_wins_at_first_contact_with_duration_zero():
    target = {
        "type": "Poly",
        "color": "green",
        "density": 0,
        "elasticity": 0,
        "vertices": [[250, 0], [250, 100], [350, 100], [350, 0]],
    }
    level = make_level(
        {"Target": target, "Ball": ball(300, 200, elasticity=0)},
        {"type": "SpecificTouch", "goal": "Target", "obj": "Ball", "duration": 0},
    )
    out = simulate_no_action(level)
    # Free fall of 85 px at g = 200 takes 0.92 s of physics, i.e. the 9th world step (0.99 s).
    assert out.success and out.time == pytest.approx(0.9)
    # A bouncy ball touches first in the same step but has left again at the step's end: the
    # contact must hold at a 0.1 s boundary, so it wins only once it settles.
    bouncy = make_level(
        {"Target": {**target, "elasticity": 1}, "Ball": ball(300, 200, elasticity=1)},
        {"type": "SpecificTouch", "goal": "Target", "obj": "Ball", "duration": 0},
    )
    assert simulate_no_action(bouncy).time > 1.0


def test_many_in_goal_counts_any_listed_object():
    level = make_level(
        {"Cup": cup(400, 500, 100), "Far": ball(100, 300), "Near": ball(450, 200)},
        {"type": "ManyInGoal", "goal": "Cup", "objlist": ["Far", "Near"], "duration": 1},
    )
    assert simulate_no_action(level).success


def test_the_placed_tool_can_be_the_target():
    level = make_level(
        {"Cup": cup(400, 500, 100)}, {"type": "SpecificInGoal", "goal": "Cup", "obj": "PLACED", "duration": 1}
    )
    assert simulate(level, "obj1", (450, 200)).success
    assert not simulate(level, "obj1", (200, 200)).success


def test_initial_velocity_is_honoured():
    level = make_level({"Ball": ball(300, 16, velocity=[100, 0])}, None)
    out = simulate_no_action(level, max_time=0.5, path=True, stop_early=False)
    assert out.path.positions("Ball")[-1, 0] > 340


def test_dynamic_bodies_never_sleep():
    # A ball at rest on a table for 5 s (when the Python engine would have put it to sleep) is
    # still simulated: a box dropped from high up later knocks it off.
    level = make_level(
        {
            "Table": TABLE,
            "Ball": ball(280, 216),
            "Box": {
                "type": "Poly",
                "color": "blue",
                "density": 5,
                "vertices": [[290, 570], [290, 598], [310, 598], [310, 570]],
            },
        },
        None,
    )
    out = simulate_no_action(level, stop_early=False, path=True)
    x = out.path.positions("Ball")[:, 0]
    assert x[10] == pytest.approx(280) and abs(x[-1] - 280) > 20
