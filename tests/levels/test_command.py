"""The level commands: generate (with a split), show and sheet."""

from __future__ import annotations

import json
from pathlib import Path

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


def test_show_draws_the_three_tools_beside_the_scene_as_the_game_does(tmp_path):
    import numpy as np
    from PIL import Image

    from virtualtools.world import load_level

    drop = Path(__file__).resolve().parents[2] / "docs" / "examples" / "drop.json"
    r = CliRunner().invoke(app, ["show", str(drop), "--out", str(tmp_path / "s.png"), "--size", "600"])
    assert r.exit_code == 0, r.output
    img = np.asarray(Image.open(tmp_path / "s.png").convert("RGB")).astype(int)
    assert img.shape[:2] == (600, 750)  # the scene and the original's 150-px strip
    blue = (img[..., 2] > 200) & (img[..., 0] < 60) & (img[..., 1] < 60)
    level = load_level(drop)
    for i, name in enumerate(level.tool_order):  # each box (96 px, 137 + 110 i from the top) holds its tool
        top = 137 + 110 * i
        box = blue[top : top + 96, 600 + 30 : 600 + 126]
        area = sum(
            abs(sum(x1 * y2 - x2 * y1 for (x1, y1), (x2, y2) in zip(p, p[1:] + p[:1]))) / 2
            for p in map(list, level.tools[name])
        )
        assert abs(box.sum() - area) < 0.25 * area + 40, (name, box.sum(), area)  # drawn at the scene's scale
    r = CliRunner().invoke(app, ["show", str(drop), "--out", str(tmp_path / "n.png"), "--size", "600", "--no-tools"])
    assert np.asarray(Image.open(tmp_path / "n.png")).shape[:2] == (600, 600)
