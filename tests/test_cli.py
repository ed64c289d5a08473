"""The command line as a user meets it: every error is one line on stderr with a non-zero exit
(no traceback unless --debug), and the commands that show, check and list levels."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from PIL import Image
from typer.testing import CliRunner

import virtualtools
from virtualtools.cli import app
from virtualtools.levels import SUITE_DIR
from virtualtools.levels.grid_rate import grid
from virtualtools.world import load_level, simulate

LEVEL = SUITE_DIR / "Nudge_A.json"


def run(*args: str):
    return CliRunner().invoke(app, [str(a) for a in args])


def assert_one_line_error(r, code: int | None = None, *needles: str) -> str:
    assert r.exit_code != 0, r.output
    if code is not None:
        assert r.exit_code == code, r.output
    assert "Traceback" not in r.output
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith("error: ")
    for n in needles:
        assert n in lines[0], lines[0]
    return lines[0]


@pytest.fixture
def bad_level(tmp_path):
    """A file the validator refuses (a LevelError): no ``objects``."""
    d = json.loads(LEVEL.read_text())
    d["world"].pop("objects")
    p = tmp_path / "bad" / "Bad.json"
    p.parent.mkdir()
    p.write_text(json.dumps(d))
    return p


@pytest.fixture
def not_a_folder(tmp_path):
    """A path under a regular file: no folder can be made there (even as root)."""
    f = tmp_path / "afile"
    f.write_text("x")
    return f / "sub"


def test_version_prints_package_and_engine():
    r = run("--version")
    assert r.exit_code == 0
    info = virtualtools.engine_info()
    assert f"virtualtools {info['package']}" in r.stdout
    assert info["chipmunk_js"] in r.stdout and info["bundle_sha256"] in r.stdout


def test_no_arguments_prints_the_help():
    r = run()
    assert r.exit_code == 0 and "check" in r.stdout and "simulate" in r.stdout


def test_show_missing_file(tmp_path):
    assert_one_line_error(run("show", tmp_path / "missing.json"), 1, "missing.json")


@pytest.mark.parametrize(
    "command",
    [["show", "{f}"], ["simulate", "{f}", "--tool", "obj1", "--at", "100,100"], ["sheet", "{d}"], ["check", "{f}"]],
    ids=["show", "simulate", "sheet", "check"],
)
def test_level_error_is_one_line(command, bad_level):
    args = [a.format(f=bad_level, d=bad_level.parent) for a in command]
    assert_one_line_error(run(*args), 1, "Bad.json", "objects")


def test_unknown_template_did_you_mean_is_the_one_line():
    line = assert_one_line_error(run("generate", "--template", "Basci"), 1)
    assert "did you mean 'Basic'" in line and not line.startswith('error: "')


@pytest.mark.parametrize("split", ["3", "2/2", "a/b", "-1/4"])
def test_bad_split(split, tmp_path):
    args = ["generate", "--template", "Basic", "--count", "3", "--split", split, "--out", tmp_path]
    assert_one_line_error(run(*args), 2, "--split")


def test_sheet_columns_zero(tmp_path):
    assert_one_line_error(run("sheet", SUITE_DIR, "--columns", "0", "--out", tmp_path / "s.png"), 2, "--columns", "0")


def test_generate_negative_count_fails(tmp_path):
    line = assert_one_line_error(run("generate", "--template", "Basic", "--count", "-3", "--out", tmp_path), 2)
    assert "--count" in line and "-3" in line
    assert not list(tmp_path.iterdir())


def test_negative_seed_fails(tmp_path):
    assert_one_line_error(run("generate", "--template", "Basic", "--seed", "-1", "--out", tmp_path), 2, "--seed")


def test_unwritable_out_fails_before_the_work(not_a_folder):
    assert_one_line_error(run("generate", "--template", "Basic", "--count", "2", "--out", not_a_folder), 1, "--out")
    assert_one_line_error(run("show", LEVEL, "--out", not_a_folder / "x.png"), 1, "--out")
    assert_one_line_error(run("sheet", SUITE_DIR, "--out", not_a_folder / "s.png"), 1, "--out")


@pytest.mark.parametrize("at", ["12", "1,2,3", "x,y", "nan,3"])
def test_bad_position(at):
    assert_one_line_error(run("simulate", LEVEL, "--tool", "obj1", "--at", at), 2, "--at")


def test_unknown_tool():
    assert_one_line_error(run("simulate", LEVEL, "--tool", "obj9", "--at", "100,300"), 1, "obj9")


def test_unknown_command():
    assert_one_line_error(run("nosuch"), 2, "nosuch")


def test_debug_shows_the_traceback(tmp_path):
    cmd = [sys.executable, "-m", "virtualtools.cli"]
    plain = subprocess.run([*cmd, "show", str(tmp_path / "missing.json")], capture_output=True, text=True)
    assert plain.returncode == 1 and "Traceback" not in plain.stderr
    assert len(plain.stderr.strip().splitlines()) == 1
    debug = subprocess.run([*cmd, "--debug", "show", str(tmp_path / "missing.json")], capture_output=True, text=True)
    assert debug.returncode != 0 and "Traceback" in debug.stderr and "LevelError" in debug.stderr


def test_check_prints_validity_no_action_and_guessing_rates():
    r = run("check", LEVEL, "--step", "60", "--json")
    assert r.exit_code == 0, r.output
    rec = json.loads(r.stdout)
    assert rec["valid"] and rec["no_action"]["success"] is False
    assert rec["engine"] == virtualtools.engine_info()
    # The stored 20-px grid hits that lie on the 60-px grid (same offset) are the successes.
    meta = load_level(LEVEL).meta
    coarse = set(grid(60))
    for tool, g in rec["guessing"].items():
        assert g["successes"] == sum(tuple(p) in coarse for p in meta["guessing_hits"][tool])
        assert g["grid"] == len(coarse) and g["rate"] == pytest.approx(g["successes"] / g["legal"])
    text = run("check", LEVEL, "--step", "60")
    assert text.exit_code == 0 and "valid" in text.stdout and "no action: fails" in text.stdout
    assert all(t in text.stdout for t in rec["guessing"])


def test_show_placement_trajectory_png_and_gif(tmp_path):
    sol = load_level(LEVEL).meta["solutions"][0]
    at = "{},{}".format(*sol["position"])
    r = run("show", LEVEL, "--tool", sol["tool"], "--at", at, "--out", tmp_path / "t.png")
    assert r.exit_code == 0, r.output
    assert (tmp_path / "t.png").read_bytes()[:4] == b"\x89PNG"
    r = run("show", LEVEL, "--tool", sol["tool"], "--at", at, "--gif", "--out", tmp_path / "t.gif")
    assert r.exit_code == 0, r.output
    n = len(simulate(load_level(LEVEL), sol["tool"], sol["position"], path=True).path.times)
    with Image.open(tmp_path / "t.gif") as im:
        assert im.format == "GIF" and 1 < im.n_frames <= n
    assert_one_line_error(run("show", LEVEL, "--tool", "obj1"), 2, "--at")
    assert_one_line_error(run("show", LEVEL, "--gif"), 2, "--gif")


def test_levels_takes_a_file_or_a_folder_and_explains_its_columns(bad_level):
    from virtualtools.world.command import LEVEL_COLUMNS

    r = run("levels", LEVEL, bad_level.parent)
    assert r.exit_code == 0, r.output
    assert "Nudge_A" in r.stdout and "Bad" in r.stdout and "Columns:" in r.stdout
    for col, text in LEVEL_COLUMNS.items():
        assert f"{col}: {text}" in r.stdout
    assert "Columns:" in run("levels", "--help").stdout
    assert_one_line_error(run("levels", bad_level.parent / "absent"), 1, "absent")


def test_replay_humans_json_carries_the_engine(tmp_path):
    meta = load_level(LEVEL).meta
    sol, fail = meta["solutions"][0], meta["failures"][0]
    csv = tmp_path / "humans.csv"
    csv.write_text(
        "ID,Trial,Tool,PosX,PosY,SuccessPlace\n"
        f"S1,Nudge_A,{sol['tool']},{sol['position'][0]},{sol['position'][1]},True\n"
        f"S2,Nudge_A,{fail['tool']},{fail['position'][0]},{fail['position'][1]},False\n"
    )
    out = tmp_path / "replay.json"
    r = run("replay-humans", "--levels", SUITE_DIR, "--humans", csv, "--no-launch-swap", "--json", out)
    assert r.exit_code == 0, r.output
    rec = json.loads(out.read_text())
    assert rec["engine"] == virtualtools.engine_info()
    assert rec["agreement"] == rec["total"] == 2 and len(rec["rows"]) == 2
    csv.write_text("ID,Trial\nS1,Nudge_A\n")
    assert_one_line_error(run("replay-humans", "--levels", SUITE_DIR, "--humans", csv), 1, "humans.csv", "column")
    assert_one_line_error(run("replay-humans", "--levels", SUITE_DIR, "--humans", tmp_path / "none.csv"), 1, "none.csv")


def test_simulate_says_when_a_failure_came_to_rest_and_that_the_time_out_is_what_is_reported():
    drop = Path(__file__).resolve().parents[1] / "docs" / "examples" / "drop.json"
    r = run("simulate", drop, "--tool", "obj1", "--at", "100,500")
    assert r.exit_code == 0, r.output
    assert "everything at rest at t = 6.1 s" in " ".join(r.stdout.split()) and "20 s time-out" in r.stdout
    r = run("simulate", drop, "--tool", "obj1", "--at", "100,500", "--full")
    assert "failure at the 20 s time-out" in " ".join(r.stdout.split())
    r = run("simulate", drop, "--tool", "obj1", "--at", "250,400")
    assert "success at t = 4.7 s" in r.stdout
