"""Every leaderboard row is what its recorded command gives: the commands the score files
record are the rows' commands, and the two cheapest rows, made again, are the committed files."""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SCRIPT = REPO / "benchmarks" / "leaderboard.py"


def board():
    spec = importlib.util.spec_from_file_location("leaderboard", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    sys.modules["leaderboard"] = module  # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def test_every_row_has_a_score_file_recording_its_command():
    lb = board()
    for row, setup in lb.rows():
        path = lb.BOARD / f"{setup}-{row.key}.json"
        assert path.is_file(), f"{path.name}: no score file for row {row.key!r} (make leaderboard)"
        rec = json.loads(path.read_text())
        assert rec["command"] == row.command(setup), path.name
        assert rec["setup"] == setup and rec["verified"] is (None if row.key == "people" else True), path.name
        assert {"virtualtools", "engine", "numpy", "python", "git_commit"} <= set(rec["provenance"]), path.name
        if row.kind in ("ssup", "guessing") or ":" in row.kind:
            assert rec["runs"] is not None and rec["seed"] == 0, path.name
        if row.kind == "ssup":
            assert {"n_init", "n_sims", "threshold", "epsilon", "noise_direction"} <= set(rec["config"]), path.name


def test_no_score_file_names_a_machine_path():
    # The repository's own parent folder and the usual roots of a checkout or a temporary folder.
    roots = [str(REPO.parent) + "/", *(f"/{top}/" for top in ("home", "tmp", "work"))]
    for path in (REPO / "docs" / "leaderboard").glob("*.json"):
        text = path.read_text()
        assert not [r for r in roots if r in text], path.name


def test_the_page_is_what_the_score_files_render():
    lb = board()
    assert lb.render() in lb.PAGE.read_text()


@pytest.mark.slow
def test_the_two_cheapest_rows_regenerate_exactly(shared_levels, humans):
    """People's row and the exact random row of generated_to_people, made again by their
    commands in a fresh folder (the random rates from scratch, in the session's own cache)."""
    r = subprocess.run(
        [sys.executable, str(SCRIPT), "check", "--rows", "people", "random", "--setups", "generated_to_people"],
        capture_output=True, text=True, timeout=1500, cwd=REPO,
        env={**os.environ, "L": str(shared_levels), "H": str(humans)},
    )  # fmt: skip
    assert r.returncode == 0, r.stdout + r.stderr
    assert r.stdout.count("the same as the committed file") == 2, r.stdout
