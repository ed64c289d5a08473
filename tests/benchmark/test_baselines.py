"""The exact random baseline (the grid's guessing rates, with replacement) and the cache-ranking
baseline (real simulations; its log scores like any agent's)."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

import virtualtools as vt
import virtualtools.benchmark.baselines as bl
from virtualtools.benchmark import Fold, load_setups
from virtualtools.benchmark.scoring import geometric_metrics, score_log
from virtualtools.envs.levels import SUITE_DIR


def test_the_guessing_rate_is_the_suites_grid_rate():
    # HighShafts has the fewest legal grid points of the suite (812): the cheapest exact check.
    level = vt.load_level(SUITE_DIR / "HighShafts.json")
    meta = json.loads((SUITE_DIR / "HighShafts.json").read_text())["meta"]
    assert meta["guessing_grid"]["step"] == bl.STEP and meta["guessing_grid"]["offset"] == bl.STEP / 2
    rates = bl.guessing_rate(level)
    for tool, (hits, legal) in meta["guessing_counts"].items():
        assert rates[tool] == pytest.approx(hits / legal)
    assert bl.guessing_rate(level) == rates  # read back from the cache


def test_the_random_baseline_is_the_exact_expectation_per_level(monkeypatch):
    s = load_setups()
    rates = {n: {"a": 0.01 * (k % 7), "b": 0.05, "c": 0.0} for k, n in enumerate(s.test_levels("within_template"))}
    monkeypatch.setattr(bl, "guessing_rate", lambda level, **k: rates[level.name])
    monkeypatch.setattr(type(s), "level", lambda self, name, root=None: type("L", (), {"name": name})())
    res = bl.random_baseline(s, "within_template")
    f0 = s.fold("within_template", 0)
    expect = np.mean([geometric_metrics(np.mean(list(rates[n].values())))["auccess10"] for n in f0.test])
    assert res.per_fold.loc[0, "auccess10"] == pytest.approx(expect)
    assert len(res.per_fold) == 10


def test_the_ranking_baseline_plays_the_best_training_actions_first(tmp_path):
    real = load_setups()
    fold = Fold("within_template", 0, ("Basic_0", "Basic_1"), ("Basic_2",))
    small = dataclasses.replace(real, folds={"within_template": (fold,)})
    log = bl.ranking_log(small, "within_template", per_tool=8, seed=1)
    train = np.array([bl.outcomes(real.level(n), 8, 1)["reward"] for n in fold.train])
    slots, pts = bl.candidates(8, 1)
    order = bl.ranking(train)
    means = [np.nanmean(train[:, k]) for k in order if np.isfinite(train[:, k]).any()]
    assert means == sorted(means, reverse=True)
    assert list(zip(log["x"], log["y"])) == [tuple(pts[k]) for k in order[: len(log)]]
    legal = log[log["outcome"] != "illegal"]
    assert list(legal["attempt"]) == list(range(1, len(legal) + 1))
    level = real.level("Basic_2")
    for row in legal.itertuples():  # the logged outcomes are the engine's
        assert vt.simulate(level, row.tool, (row.x, row.y)).success == (row.outcome == "success")
    path = tmp_path / "ranking.csv"
    log.to_csv(path, index=False)
    res = score_log(path, small, "within_template")
    assert res.per_fold.loc[0, "sims_per_attempt"] == 0


def test_the_packages_agents_play_a_setup_into_a_scorable_log(tmp_path):
    from virtualtools.benchmark.agents import agent_log

    real = load_setups()
    small = dataclasses.replace(
        real, folds={"within_template": (Fold("within_template", 0, ("Basic_0",), ("Basic_2", "Basic_5")),)}
    )
    log = agent_log("ssup", small, "within_template", runs=2, seed=3)
    again = agent_log("ssup", small, "within_template", runs=2, seed=3)
    assert log.equals(again)  # seeded
    assert set(log["level"]) == {"Basic_2", "Basic_5"} and set(log["run"]) == {0, 1}
    assert (log["simulations"] >= 0).all() and log.groupby(["level", "run"])["simulations"].sum().gt(0).all()
    level = real.level("Basic_2")
    for row in log[log["level"] == "Basic_2"].itertuples():
        assert vt.simulate(level, row.tool, (row.x, row.y)).success == (row.outcome == "success")
    path = tmp_path / "ssup.csv"
    log.to_csv(path, index=False)
    res = score_log(path, small, "within_template")
    assert res.per_fold.loc[0, "sims_per_attempt"] > 0


def test_peoples_row_scores_their_counted_placements(humans):
    from virtualtools.analysis import read_people

    s = load_setups()
    res = bl.people_result(s, "generated_to_people", humans)
    people = read_people(humans)
    basic = res.per_level[(res.per_level["fold"] == 0) & (res.per_level["level"] == "Basic")].iloc[0]
    assert basic["solved10"] == pytest.approx(people.outcomes["Basic"].curve(10)[-1])
    assert res.per_fold["auccess10"].nunique() == 1 and len(res.per_fold) == 10


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["baseline", "nope", "--setup", "within_template"], "no baseline 'nope'"),
        (["baseline", "ranking", "--setup", "within_template"], "give --out FILE"),
        (["baseline", "ssup", "--setup", "within_template"], "give --out FILE"),
        (["baseline", "random", "--setup", "generated_to_people"], "give --levels"),
        (["baseline", "people", "--setup", "generated_to_people"], "needs --humans"),
        (["baseline", "random", "--setup", "within"], "no setup 'within'"),
    ],
)
def test_the_baseline_command_refuses_in_one_line(args, message):
    from typer.testing import CliRunner

    from virtualtools.cli import app

    out = CliRunner().invoke(app, args)
    assert out.exit_code == 1 and message in out.output, out.output


def test_the_random_rows_human_fit_scores_guessing_capped_at_ten(monkeypatch, humans, shared_levels):
    from virtualtools.analysis import read_people
    from virtualtools.analysis.metrics import rmse

    s = load_setups()
    monkeypatch.setattr(bl, "guessing_rate", lambda level, **k: {"a": 0.1, "b": 0.0, "c": 0.05})
    res = bl.random_baseline(s, "generated_to_people", people_levels=shared_levels, people=humans)
    people = read_people(humans)
    h = [people.outcomes[n].mean_attempts() for n in s.fold("generated_to_people", 0).test]
    expect = rmse([geometric_metrics(0.05)["attempts"]] * len(h), h)  # E[min(G, 10)], as an agent's
    assert res.per_fold.loc[0, "attempt_rmse"] == pytest.approx(expect)


def test_ssup_samples_uniformly_on_a_level_with_no_dynamic_object():
    from virtualtools.benchmark.agents import agent_log

    real = load_setups()
    assert not real.level("Delivery_0").dynamic_objects()  # the target is the placed tool
    small = dataclasses.replace(
        real, folds={"within_template": (Fold("within_template", 0, ("Basic_0",), ("Delivery_0", "Basic_2")),)}
    )
    log = agent_log("ssup", small, "within_template", seed=1)
    assert set(log["level"]) == {"Delivery_0", "Basic_2"}
    assert log.attrs["notes"] and "uniform prior on 1 level(s)" in log.attrs["notes"][0]
    assert agent_log("sim_update", small, "within_template", seed=1).attrs["notes"] == []  # uniform anyway
