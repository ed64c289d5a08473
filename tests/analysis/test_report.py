"""``vtools report`` end to end on small files, and its error messages."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

import virtualtools
from virtualtools.cli import app

HEADER = "ID,Trial,AttemptNum,Tool,PosX,PosY,Time,SuccessTrial,TrialOrder,SuccessPlace\n"
RUNS = "Trial,Idx,AttemptNum,TotalAttempts,Tool,PosX,PosY\n"


@pytest.fixture
def files(tmp_path):
    people = tmp_path / "people.csv"
    people.write_text(
        HEADER
        + "".join(
            f"S{i},{lvl},0,obj1,{100 + i},{300 + i},1000,True,0,{'True' if i % 3 else 'False'}\n"
            for i in range(6)
            for lvl in ("Basic", "Gap")
        )
    )
    runs = tmp_path / "runs.csv"
    runs.write_text(
        RUNS
        + "".join(
            f"{lvl},{i},0,{1 + i % 2},obj1,200,300\n{lvl},{i},1,{1 + i % 2},obj1,210,300\n"
            for i in range(8)
            for lvl in ("Basic", "Gap")
        )
    )
    return people, runs


def test_report_writes_markdown_html_json(tmp_path, files):
    people, runs = files
    out = tmp_path / "out"
    result = CliRunner().invoke(
        app, ["report", "--humans", str(people), "--model", f"toy={runs}", "--out", str(out), "--replicates", "50"]
    )
    assert result.exit_code == 0, result.output
    assert "toy" in result.output and "Avg attempts" in result.output
    md = (out / "report.md").read_text()
    assert "## Table 1" in md and "| toy |" in md and "figures/attempts.png" in md
    html = (out / "report.html").read_text()
    assert "<table>" in html and "figures/curves_first_model.png" in html
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["levels"] == ["Basic", "Gap"]
    assert metrics["engine"] == virtualtools.engine_info()
    toy = metrics["rows"][1]
    assert toy["name"] == "toy" and toy["accuracy"] == pytest.approx(1.0)
    assert toy["avg_attempts"] == pytest.approx(1.5)
    assert metrics["bootstrap"] == {"replicates": 50, "seed": 0}
    assert metrics["rows"][0]["attempt_rmse"] is None  # people have no RMSE: null, not NaN
    for png in ("attempts.png", "accuracy.png", "curves_first_model.png"):
        assert (out / "figures" / png).stat().st_size > 1000


def test_report_errors_name_the_file(tmp_path, files):
    people, _ = files
    bad = tmp_path / "bad.csv"
    bad.write_text("Trial,Idx\nBasic,0\n")
    result = CliRunner().invoke(
        app, ["report", "--humans", str(people), "--model", f"bad={bad}", "--out", str(tmp_path / "o")]
    )
    assert result.exit_code == 1
    assert "bad.csv" in result.output and "TotalAttempts" in result.output
    other = tmp_path / "other.csv"
    other.write_text(RUNS + "Chaining,0,0,1,obj1,1,1\n")
    result = CliRunner().invoke(
        app, ["report", "--humans", str(people), "--model", f"o={other}", "--out", str(tmp_path / "o")]
    )
    assert result.exit_code == 1 and "other.csv" in result.output and "none of its levels" in result.output
    result = CliRunner().invoke(
        app, ["report", "--humans", str(people), "--model", "noequals", "--out", str(tmp_path / "o")]
    )
    assert result.exit_code != 0 and "NAME=PATH" in result.output
