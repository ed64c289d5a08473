"""The level commands: generate (with a split), show and sheet."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

import virtualtools
from virtualtools.cli import app
from virtualtools.levels import SUITE_DIR

FILES = sorted(SUITE_DIR.glob("*.json"))


@pytest.mark.slow
def test_generate_show_sheet(tmp_path):
    runner = CliRunner()
    r = runner.invoke(
        app,
        [
            "generate",
            "--template",
            "Dominoes",
            "--count",
            "3",
            "--seed",
            "5",
            "--out",
            str(tmp_path / "g"),
            "--split",
            "2/1",
            "--jobs",
            "1",
        ],
    )
    assert r.exit_code == 0, r.output
    train, val = (
        sorted((tmp_path / "g" / "train").glob("*.json")),
        sorted((tmp_path / "g" / "validation").glob("*.json")),
    )
    assert len(train) == 2 and len(val) == 1
    meta = json.loads(train[0].read_text())["meta"]
    assert meta["generator"] == "Dominoes" and meta["engine"] == virtualtools.engine_info()
    r = runner.invoke(app, ["show", str(FILES[0]), "--out", str(tmp_path / "one.png")])
    assert r.exit_code == 0, r.output
    assert (tmp_path / "one.png").read_bytes()[:4] == b"\x89PNG"
    r = runner.invoke(app, ["sheet", str(tmp_path / "g" / "train"), "--out", str(tmp_path / "sheet.png")])
    assert r.exit_code == 0, r.output
    assert (tmp_path / "sheet.png").stat().st_size > 1000
