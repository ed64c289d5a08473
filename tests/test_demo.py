"""`vtools demo` (what `make demo` runs) and `vtools check-suite`, as a user runs them."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from PIL import Image

TOOL_GAMES = Path(__file__).resolve().parents[1] / ".." / "shared" / "tool-games"


@pytest.fixture
def tool_games() -> Path:
    if not TOOL_GAMES.is_dir():
        pytest.skip("needs the published tool-games data at ../shared/tool-games (absent here)")
    return TOOL_GAMES.resolve()


def vtools(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "virtualtools.cli", *args], capture_output=True, text=True)


@pytest.mark.slow
def test_the_demo_plays_ssup_and_draws_its_placements(tmp_path):
    out = tmp_path / "demo" / "ssup.png"
    r = vtools("demo", "--level", "TwinShafts_A", "--runs", "2", "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert "SSUP on TwinShafts_A" in r.stdout and "accuracy" in r.stdout
    assert Image.open(out).size == (1000, 530)


def test_the_demo_refuses_an_unknown_level_in_one_line(tmp_path):
    r = vtools("demo", "--level", "Nope", "--out", str(tmp_path / "x.png"))
    assert r.returncode != 0 and "Traceback" not in r.stderr
    assert "no level 'Nope'" in r.stderr and "Bridge_A" in r.stderr


def test_the_demo_compares_with_people_on_a_paper_level(tmp_path, tool_games):
    level = tool_games / "levels" / "Original" / "Shafts_A.json"
    humans = tool_games / "data" / "original_levels" / "humans" / "FullGameSuccessData.csv"
    r = vtools("demo", "--level", str(level), "--humans", str(humans), "--runs", "1", "--out", str(tmp_path / "d.png"))
    assert r.returncode == 0, r.stderr
    assert "people" in r.stdout


def test_the_demo_compares_a_release_file_with_the_people_who_played_it(tmp_path, tool_games):
    # The release's Launch_A.json is the level of the Launch_B trial (ENGINE-FIDELITY 3.2): people
    # on it solved 98 % in 1.91 attempts; the Launch_A trial's 0.48 / 8.90 are another level's.
    level = tool_games / "levels" / "Original" / "Launch_A.json"
    humans = tool_games / "data" / "original_levels" / "humans" / "FullGameSuccessData.csv"
    args = ["demo", "--level", str(level), "--humans", str(humans), "--runs", "1"]
    r = vtools(*args, "--out", str(tmp_path / "d.png"))
    assert r.returncode == 0, r.stderr
    assert "SSUP on Launch_B" in r.stdout
    people = next(line for line in r.stdout.splitlines() if "people" in line and "0." in line)
    assert "46" in people and "0.98" in people and "1.91" in people, people
    r = vtools(*args, "--no-launch-swap", "--out", str(tmp_path / "e.png"))
    people = next(line for line in r.stdout.splitlines() if "people" in line and "0." in line)
    assert "0.48" in people and "8.90" in people, people


@pytest.mark.slow
def test_check_suite_simulates_the_certified_placements():
    r = vtools("check-suite")
    assert r.returncode == 0, r.stderr
    assert "placements behave as certified" in r.stdout
