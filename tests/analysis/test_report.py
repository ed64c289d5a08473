"""``vtools report`` end to end on small files, and its error messages."""

from __future__ import annotations

import json
from pathlib import Path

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


def test_a_new_level_gets_a_report_without_people(tmp_path):
    # The cognitive scientist's path: a level of one's own, two agents on it, no people yet.
    from virtualtools.experiment.runner import load_levels, run_sweep

    drop = Path(__file__).resolve().parents[2] / "docs" / "examples" / "drop.json"
    levels = load_levels([drop])
    for agent in ("ssup", "guessing"):
        run_sweep(agent, levels, 6, tmp_path / f"{agent}.csv", seed=0)
    out = tmp_path / "report"
    args = ["report", "--model", f"ssup={tmp_path / 'ssup.csv'}", "--model", f"guessing={tmp_path / 'guessing.csv'}"]
    r = CliRunner().invoke(app, [*args, "--levels", str(drop), "--out", str(out), "--replicates", "50"])
    assert r.exit_code == 0, r.output
    md = (out / "report.md").read_text()
    assert md.startswith("# Models (no people's data)")
    assert "| Model | Avg attempts | Accuracy | AUCCESS |" in md and "RMSE" not in md
    assert "| drop | ssup | guessing | 6/6 |" in md  # level by level, from the runs (Fisher, Mann-Whitney)
    for png in ("levels.png", "curves_first_model.png", "curves_all_models.png", "placements_1.png"):
        assert (out / "figures" / png).stat().st_size > 5000, png
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["people"] is False and [r["name"] for r in metrics["rows"]] == ["ssup", "guessing"]
    assert metrics["pairs_per_level"][0]["fisher_p"] <= 1


def test_on_the_papers_levels_the_papers_values_stand_beside_ours(tmp_path, tool_games):
    humans = tool_games / "data" / "original_levels" / "humans" / "FullGameSuccessData.csv"
    models = tool_games / "data" / "original_levels" / "models"
    out = tmp_path / "r"
    args = ["report", "--humans", str(humans), "--model", f"ssup_full={models / 'ssup_full.csv'}"]
    args += ["--model", f"ablations_pri_phys={models / 'ablations_pri_phys.csv'}", "--out", str(out)]
    r = CliRunner().invoke(app, [*args, "--replicates", "0"])
    assert r.exit_code == 0, r.output
    md = (out / "report.md").read_text()
    assert "## Table 1 beside the paper's" in md
    assert "| ssup_full | Full Model | 4.24 / 4.24 |" in md and "2.21 / 2.21" in md
    # Table S1, re-aligned (alphabetical order, the Launch swap undone): the published runs give it back.
    assert "| Basic | 0.063 / 0.063 |" in md and "| Launch_A | 0.121 / 0.121 |" in md
    assert "| Falling_A | 0.261 / 0.261 |" in md
    assert "Each model against ssup_full (paired over levels)" in md


def test_a_run_pair_with_nothing_to_test_says_so():
    """Two models whose every run took the same attempts: no Mann-Whitney p (not 'nan')."""
    import numpy as np

    from virtualtools.analysis.loading import Dataset
    from virtualtools.analysis.outcomes import SampleOutcomes
    from virtualtools.analysis.paired import run_pairs
    from virtualtools.analysis.report import run_rows

    same = {"L": SampleOutcomes.from_runs(np.array([1.0, 1.0, 1.0]))}
    pairs = run_pairs([Dataset("a", "a", same), Dataset("b", "b", dict(same))], ["L"])
    _, rows = run_rows(pairs)
    assert rows[0][-1] == "– (every run the same)" and rows[0][5] == "1"
