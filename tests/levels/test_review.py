"""``vtools check`` as a design review, and ``vtools run`` refusing by the same rule: levels a
new user writes by mistake (no goal, objects inside each other, a tool that fits nowhere, a goal
met with no action), as the commands report them."""

from __future__ import annotations

import copy
import json
import subprocess
import sys
from pathlib import Path

import pytest

from virtualtools.levels.review import overlaps, review
from virtualtools.world import Level, load_level

DROP = Path(__file__).resolve().parents[2] / "docs" / "examples" / "drop.json"


def vtools(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "virtualtools.cli", *args], capture_output=True, text=True, timeout=600
    )


def variant(tmp_path: Path, name: str, change) -> Path:
    d = json.loads(DROP.read_text())
    change(d)
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(d))
    return path


def no_goal(d):
    d["world"]["gcond"] = None


def ball_in_shelf(d):
    d["world"]["objects"]["Ball"]["position"] = [200, 315]  # its centre 5 px above the shelf's bottom


def huge_tool(d):
    d["tools"]["obj3"] = [[[-300, -300], [-300, 300], [300, 300], [300, -300]]]


def ball_in_cup(d):
    d["world"]["objects"]["Ball"]["position"] = [400, 25]
    d["world"]["gcond"]["duration"] = 0.5


def test_the_example_level_passes_the_review():
    assert review(load_level(DROP)) == []


def test_a_level_without_a_goal_is_an_error_in_check_and_refused_by_run(tmp_path):
    path = variant(tmp_path, "NoGoal", no_goal)
    r = vtools("check", str(path), "--step", "60")
    assert r.returncode == 1, r.stdout + r.stderr
    assert "cannot be played" in r.stdout and "no goal condition" in r.stdout
    r = vtools("run", "--agent", "ssup", "--levels", str(path), "--runs", "1", "--out", str(tmp_path / "r.csv"))
    assert r.returncode == 1 and "cannot be played" in r.stderr and "no goal condition" in r.stderr
    assert "Traceback" not in r.stderr and not (tmp_path / "r.csv").exists()


def test_objects_that_start_inside_each_other_are_a_warning(tmp_path):
    path = variant(tmp_path, "Inside", ball_in_shelf)
    (found,) = overlaps(load_level(path))
    assert found.where == ("Shelf", "Ball") and "overlap by 20.0 px" in found.message
    r = vtools("check", str(path), "--step", "60")
    assert r.returncode == 0 and "warning: objects 'Shelf' and 'Ball' overlap" in r.stdout
    assert vtools("check", str(path), "--step", "60", "--strict").returncode == 1


def test_static_scenery_may_meet_and_the_papers_resting_struts_are_not_overlaps(tool_games_levels):
    # The paper's Table_A rests a strut 1 px into the floor: no warning for that.
    for name in ("Table_A", "Table_B", "Unsupport", "Bridge", "Catapult"):
        assert overlaps(load_level(tool_games_levels / "Original" / f"{name}.json")) == [], name


def test_a_tool_that_fits_nowhere_is_a_warning_and_run_refuses_it_with_exit_1(tmp_path):
    path = variant(tmp_path, "Huge", huge_tool)
    r = vtools("check", str(path), "--step", "60", "--json")
    record = json.loads(r.stdout)
    assert r.returncode == 0 and record["guessing"]["obj3"]["legal"] == 0
    assert [f["code"] for f in record["findings"]] == ["tool-fits-nowhere"]
    assert vtools("check", str(path), "--step", "60", "--strict").returncode == 1
    r = vtools("run", "--agent", "guessing", "--levels", str(path), "--runs", "1", "--out", str(tmp_path / "r.csv"))
    assert r.returncode == 1, r.stderr  # README: 1 for a level error, 2 for a bad command line
    assert "tool 'obj3' has no legal placement" in r.stderr


def test_a_goal_met_with_no_action_is_a_warning(tmp_path):
    path = variant(tmp_path, "Done", ball_in_cup)
    r = vtools("check", str(path), "--step", "60")
    assert r.returncode == 0 and "warning: the goal is met with no action" in r.stdout


def test_a_level_no_grid_placement_solves_is_a_warning():
    level = load_level(DROP)
    sealed = level.with_object(
        "Lid",
        {"type": "Poly", "color": "black", "density": 0, "vertices": [[325, 125], [325, 130], [475, 130], [475, 125]]},
    )
    codes = [f.code for f in review(sealed, grid_step=60)]
    assert codes == ["unsolved-on-grid"]


@pytest.fixture
def tool_games_levels() -> Path:
    p = Path(__file__).resolve().parents[3] / "shared" / "tool-games" / "levels"
    if not p.is_dir():
        pytest.skip("needs the published tool-games levels at ../shared/tool-games (absent here)")
    return p


def test_review_findings_are_errors_first():
    d = json.loads(DROP.read_text())
    no_goal(d)
    ball_in_shelf(d)
    level = Level.from_dict(copy.deepcopy(d))
    assert [f.severity for f in review(level, grid_step=60)] == ["error", "warning"]
