"""``vtools sensitivity``: one parameter varied, each value played by the runner and scored by
total ABCS against people; values parsed and refused by name."""

from __future__ import annotations

import csv

import pytest
from typer.testing import CliRunner

from virtualtools.agents.base import AgentError
from virtualtools.cli import app
from virtualtools.experiment.sweeps import parse_values


def test_values_are_typed_as_the_parameter():
    assert parse_values("threshold", "0.5, 0.9") == [0.5, 0.9]
    assert parse_values("n_init", "3,10") == [3, 10]
    assert parse_values("counterfactual", "true,false") == [True, False]


@pytest.mark.parametrize(
    ("param", "values", "message"),
    [
        ("thresh", "0.5,0.6", "unknown SSUP parameter 'thresh'"),
        ("n_init", "3,x", "'x' is not a valid int"),
        ("threshold", "0.5,nan", "'nan' is not a valid float"),
        ("threshold", "0.5,0.5", "given twice"),
        ("threshold", "0.5", "at least two values"),
        ("threshold", "0.5,,0.6", "an empty value"),
    ],
)
def test_bad_values_are_refused(param, values, message):
    with pytest.raises(AgentError, match=message):
        parse_values(param, values)


def test_sweep_writes_runs_table_and_plot(tool_games, tmp_path):
    level = tool_games / "levels" / "Original" / "Basic.json"
    humans = tool_games / "data" / "original_levels" / "humans" / "FullGameSuccessData.csv"
    args = ["sensitivity", "--param", "threshold", "--values", "0.5,0.95", "--levels", str(level)]
    args += ["--humans", str(humans), "--runs", "3", "--replicates", "20", "--out", str(tmp_path)]
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 0, res.output
    for v in ("0.5", "0.95"):
        rows = list(csv.DictReader(open(tmp_path / f"threshold={v}.csv")))
        assert {r["Trial"] for r in rows} == {"Basic"} and {r["Idx"] for r in rows} == {"0", "1", "2"}
    table = list(csv.DictReader(open(tmp_path / "sensitivity_threshold.csv")))
    assert [r["value"] for r in table] == ["0.5", "0.95"]
    for r in table:
        assert float(r["ci_low"]) <= float(r["total_abcs"]) <= float(r["ci_high"])
    assert (tmp_path / "figS2_threshold.png").stat().st_size > 1000
    assert "threshold=0.5: total ABCS" in res.output
    # Run again without --resume: the old run files are not silently overwritten.
    again = CliRunner().invoke(app, args)
    assert again.exit_code != 0 and "--resume" in again.output
    # With --resume nothing is replayed and the table is the same.
    resumed = CliRunner().invoke(app, [*args, "--resume"])
    assert resumed.exit_code == 0, resumed.output
    assert list(csv.DictReader(open(tmp_path / "sensitivity_threshold.csv"))) == table
