"""Scoring attempt logs: the metrics' definitions, the exact geometric baseline against seeded
sampling, malformed logs refused with a message naming the problem, paired tests, the CLI.

The logs here are made up (every placement at one point, its outcome chosen), so they are
scored with ``trust_outcomes``; test_verify.py has the engine check them."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from virtualtools.benchmark import load_setups
from virtualtools.benchmark.paired import paired
from virtualtools.benchmark.scoring import COLUMNS, LogError, geometric_metrics, level_metrics, score_log
from virtualtools.cli import app

SETUP = "within_template"


def log(solve_at, *, setup=SETUP, folds=None, runs=1, sims=3) -> pd.DataFrame:
    """A log where every test level of every fold is solved at ``solve_at(fold, level, run)``
    (None: ten failures), each attempt costing ``sims`` simulations."""
    s = load_setups()
    rows = []
    for f in s.setup(setup):
        if folds is not None and f.index not in folds:
            continue
        for lv in f.test:
            for r in range(runs):
                at = solve_at(f.index, lv, r)
                for k in range(1, (at or 10) + 1):
                    rows.append((setup, f.index, lv, k, "obj1", 100.0, 200.0, "success" if k == at else "failure",
                                 sims, r))  # fmt: skip
    return pd.DataFrame(rows, columns=[*COLUMNS, "run"])


def write(df: pd.DataFrame, tmp_path, name="runs.csv"):
    path = tmp_path / name
    df.to_csv(path, index=False)
    return path


def test_auccess_uses_phyres_log_weights():
    w = np.log(np.arange(2, 12)) - np.log(np.arange(1, 11))
    m = level_metrics(np.array([3.0, math.inf]))
    s = np.array([0, 0, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5])
    assert m["auccess10"] == pytest.approx((w * s).sum() / w.sum())
    assert m["solved10"] == 0.5 and m["attempts"] == pytest.approx(6.5)
    assert level_metrics(np.array([1.0]))["auccess10"] == 1.0 == level_metrics(np.array([1.0]))["auccess100"]
    assert level_metrics(np.array([math.inf]))["auccess10"] == 0.0


def test_the_geometric_baseline_matches_seeded_sampling():
    rng = np.random.default_rng(0)
    for p in (0.02, 0.1, 0.4):
        sampled = level_metrics(rng.geometric(p, 200_000).astype(float))
        exact = geometric_metrics(p)
        for k in ("auccess10", "auccess100", "solved10", "attempts"):
            assert exact[k] == pytest.approx(sampled[k], abs=0.01)
    assert geometric_metrics(0.0)["auccess100"] == 0.0 and geometric_metrics(1.0)["auccess10"] == 1.0


def test_a_log_is_scored_per_level_then_per_fold(tmp_path):
    s = load_setups()
    # Fold f: a level is solved at attempt f + 1 in run 0 and never in run 1.
    path = write(log(lambda f, lv, r: f + 1 if r == 0 else None, runs=2), tmp_path)
    res = score_log(path, s, SETUP, trust_outcomes=True)
    assert list(res.per_fold.index) == list(range(10))
    for f in range(10):
        expect = level_metrics(np.array([f + 1.0, math.inf]))
        row = res.per_fold.loc[f]
        for k in ("auccess10", "auccess100", "solved10", "attempts"):
            assert row[k] == pytest.approx(expect[k])
        assert row["sims_per_attempt"] == pytest.approx(3.0)
    mean, sd = res.summary()["auccess10"]
    assert mean == pytest.approx(res.per_fold["auccess10"].mean())
    assert sd == pytest.approx(res.per_fold["auccess10"].std(ddof=1))


def test_illegal_rows_and_rows_after_a_success_do_not_count(tmp_path):
    s = load_setups()
    df = log(lambda f, lv, r: 2)
    extra = df[df["attempt"] == 1].assign(outcome="illegal", attempt="", simulations=5)
    after = df[df["attempt"] == 2].assign(attempt=3, outcome="failure")
    res = score_log(write(pd.concat([df, extra, after]), tmp_path), s, SETUP, trust_outcomes=True)
    assert res.per_fold["solved10"].eq(1).all() and res.per_fold["attempts"].eq(2).all()
    assert res.per_fold["sims_per_attempt"].eq((3 + 3 + 5) / 2).all()
    assert any("after a run's first success" in n for n in res.notes)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda d: d.drop(columns="outcome"), r"missing column\(s\) \['outcome'\]"),
        (lambda d: d.assign(setup="cross_template"), "setup 'cross_template', but this is scored as 'within_template'"),
        (lambda d: d.assign(outcome=d["outcome"].where(d.index != 4, "won")), "line 6: outcome 'won'"),
        (lambda d: d.assign(x=d["x"].astype(object).where(d.index != 0, "left")), "line 2: column 'x' is 'left'"),
        (lambda d: d.assign(fold=d["fold"].where(d.index != 0, 12)), "fold 12, but 'within_template' has folds 0..9"),
        (lambda d: d.assign(simulations=-1), "column 'simulations' is '-1', expected a number >= 0"),
        (
            lambda d: d.assign(level=d["level"].where(d.index != 0, "Bridge_A")),
            r"level\(s\) \['Bridge_A'\] are not test",
        ),
        (lambda d: d[d["fold"] != 3], r"no rows for fold\(s\) \[3\]"),
        (lambda d: d[~((d["fold"] == 0) & (d["level"] == d["level"].iloc[0]))], "fold 0 has no rows for test level"),
        (lambda d: d[d["attempt"] != 2], r"attempts are \[1, 3"),
        (lambda d: pd.concat([d, d.iloc[:1]]), "attempt 1 appears twice"),
        (lambda d: d.iloc[:0], "no rows"),
    ],
)
def test_a_malformed_log_is_refused_with_what_is_wrong(tmp_path, edit, message):
    df = edit(log(lambda f, lv, r: 3))
    with pytest.raises(LogError, match=message):
        score_log(write(df, tmp_path), load_setups(), SETUP, trust_outcomes=True)


def test_an_empty_or_absent_file_is_refused(tmp_path):
    (tmp_path / "empty.csv").write_text("")
    with pytest.raises(LogError, match="empty.csv: not a readable CSV"):
        score_log(tmp_path / "empty.csv", load_setups(), SETUP, trust_outcomes=True)
    with pytest.raises(LogError, match="absent.csv: no such file"):
        score_log(tmp_path / "absent.csv", load_setups(), SETUP, trust_outcomes=True)


def test_a_partial_log_is_scored_only_when_asked(tmp_path):
    path = write(log(lambda f, lv, r: 1, folds={0, 1}), tmp_path)
    with pytest.raises(LogError, match="every fold is scored"):
        score_log(path, load_setups(), SETUP, trust_outcomes=True)
    res = score_log(path, load_setups(), SETUP, partial=True, trust_outcomes=True)
    assert list(res.per_fold.index) == [0, 1] and any("partial" in n for n in res.notes)


def test_paired_tests_see_a_better_agent(tmp_path):
    s = load_setups()
    a = score_log(
        write(log(lambda f, lv, r: None if (f + hash(lv)) % 3 else 5), tmp_path, "a.csv"), s, SETUP, trust_outcomes=True
    )
    b = score_log(
        write(log(lambda f, lv, r: 1 if (f + hash(lv)) % 4 else 2), tmp_path, "b.csv"), s, SETUP, trust_outcomes=True
    )
    tests = {(t.metric, t.unit): t for t in paired(a, b)}
    t = tests[("auccess10", "folds")]
    assert t.n == 10 and t.diff > 0.5 and t.t_p < 1e-4 and t.wilcoxon_p < 0.01
    assert tests[("auccess10", "levels")].n == len(s.test_levels(SETUP))
    same = {(t.metric, t.unit): t for t in paired(a, a)}
    assert math.isnan(same[("auccess10", "folds")].t_p) and same[("auccess10", "folds")].diff == 0


def test_the_cli_scores_compares_and_refuses_in_one_line(tmp_path):
    runner = CliRunner()
    a = write(log(lambda f, lv, r: 4), tmp_path, "a.csv")
    b = write(log(lambda f, lv, r: 1 + f % 2), tmp_path, "b.csv")
    out = runner.invoke(app, ["evaluate", "--runs", str(a), "--json", str(tmp_path / "a.json"), "--trust-outcomes"])
    assert out.exit_code == 0, out.output
    assert "within_template: 10 fold(s)" in out.output and "AUCCESS@10" in out.output
    assert "UNVERIFIED" in out.output and json.loads((tmp_path / "a.json").read_text())["verified"] is False
    out = runner.invoke(app, ["compare", str(a), str(b), "--trust-outcomes"])
    assert out.exit_code == 0, out.output
    assert "Wilcoxon p" in out.output and "AUCCESS@10" in out.output
    bad = write(log(lambda f, lv, r: 4).drop(columns="tool"), tmp_path, "bad.csv")
    out = runner.invoke(app, ["evaluate", "--runs", str(bad)])
    assert out.exit_code == 1 and "missing column(s) ['tool']" in out.output
    out = runner.invoke(app, ["evaluate", "--runs", str(a), "--setup", "nope"])
    assert out.exit_code == 1 and "no setup 'nope'" in out.output


def test_human_fit_metrics_on_the_levels_with_peoples_data(tmp_path, humans):
    s = load_setups()
    path = write(log(lambda f, lv, r: 1 + (len(lv) + r) % 6, setup="generated_to_people", runs=4), tmp_path)
    res = score_log(path, s, "generated_to_people", people=humans, trust_outcomes=True)
    for k in ("total_abcs", "attempt_rmse", "accuracy_rmse", "r_attempts"):
        assert k in res.per_fold.columns and np.isfinite(res.per_fold[k]).all()
    assert 0 < res.per_fold["total_abcs"].iloc[0] < 20


def test_paired_tests_need_the_same_setup_and_folds(tmp_path):
    s = load_setups()
    a = score_log(write(log(lambda f, lv, r: 2), tmp_path, "a.csv"), s, SETUP, trust_outcomes=True)
    part = score_log(
        write(log(lambda f, lv, r: 2, folds={0, 1}), tmp_path, "p.csv"), s, SETUP, partial=True, trust_outcomes=True
    )
    with pytest.raises(LogError, match="needs the same folds"):
        paired(a, part)
    other = write(log(lambda f, lv, r: 2, setup="cross_template"), tmp_path, "c.csv")
    out = CliRunner().invoke(app, ["compare", str(tmp_path / "a.csv"), str(other), "--trust-outcomes"])
    assert out.exit_code == 1 and "is a log of 'within_template' but" in out.output


def test_compare_says_why_a_metric_has_fewer_levels(tmp_path):
    s = load_setups()
    df = log(lambda f, lv, r: 3)
    first = s.fold(SETUP, 0).test[0]
    df.loc[df["level"] == first, "outcome"] = "illegal"  # no counted attempt on it, in any fold
    a = score_log(write(df, tmp_path, "a.csv"), s, SETUP, trust_outcomes=True)
    b = score_log(write(log(lambda f, lv, r: 2), tmp_path, "b.csv"), s, SETUP, trust_outcomes=True)
    tests = {(t.metric, t.unit): t for t in paired(a, b)}
    assert tests[("auccess10", "levels")].n == len(s.test_levels(SETUP))
    sims = tests[("sims_per_attempt", "levels")]
    assert sims.n == len(s.test_levels(SETUP)) - 1 and sims.left_out == ((first, "A"),)
    from virtualtools.benchmark.paired import table

    text = table(list(tests.values()))
    assert f"simulations per attempt over levels: 1 left out ({first}): A has no counted attempt" in text


def test_one_fold_prints_no_nan_spread(tmp_path):
    path = write(log(lambda f, lv, r: 1, folds={0}), tmp_path)
    res = score_log(path, load_setups(), SETUP, partial=True, trust_outcomes=True)
    assert "± nan" not in res.table() and "±" not in res.table()
