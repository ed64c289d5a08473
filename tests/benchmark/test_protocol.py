"""Playing the benchmark through Gymnasium as the protocol counts it: illegal placements are
free, a run has its 10 legal attempts, the log verifies, random through it scores the exact
random row, and ``vtools baseline module:Class`` plays an agent of one's own."""

from __future__ import annotations

import json
import math
import textwrap
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from virtualtools.benchmark.protocol import MAX_ILLEGAL, Evaluation
from virtualtools.benchmark.scoring import level_metrics
from virtualtools.benchmark.submission import RandomAgent, SubmissionError, load_agent, play
from virtualtools.cli import app
from virtualtools.envs.view import EnvError
from virtualtools.world.simulate import check_many

BOARD = Path(__file__).resolve().parents[2] / "docs" / "leaderboard"
OUTSIDE = {"tool": 0, "position": (9999.0, 9999.0)}


class Stubborn:
    """``illegal`` illegal placements before each legal one (a fixed failing corner)."""

    def __init__(self, illegal: int, where=(15.0, 585.0)):
        self.illegal, self.where, self.n = illegal, where, 0

    def begin(self, level, seed):
        self.n = 0

    def act(self, observation, info):
        self.n += 1
        if self.n % (self.illegal + 1):
            return OUTSIDE
        return {"tool": 0, "position": self.where}


def test_illegal_placements_are_free_and_a_run_keeps_its_ten_attempts(tmp_path):
    ev = Evaluation("within_template", tmp_path / "log.csv", folds=[0])
    fold = ev.folds()[0]
    env = next(ev.test_envs(fold))
    level = env.unwrapped.level
    spots = [(float(x), float(y)) for y in range(590, 0, -20) for x in range(10, 600, 20)]
    legal = [p for p, c in zip(spots, check_many(level, [(level.tool_order[0], p) for p in spots]), strict=True)
             if c.legal]  # fmt: skip
    agent = Stubborn(illegal=25, where=legal[0])
    agent.begin(env.level_name, env.run_seed)
    obs, info = env.reset()
    steps, done = 0, False
    while not done:
        obs, _, terminated, truncated, info = env.step(agent.act(obs, info))
        steps += 1
        done = terminated or truncated
    log = pd.read_csv(ev.save())
    legal = log[log["outcome"] != "illegal"]
    assert terminated or len(legal) == 10  # 25 illegal before each attempt did not end the run
    assert (log["outcome"] == "illegal").sum() >= 25 * len(legal) and steps == len(log)


def test_the_stated_cap_of_illegal_placements_in_a_row_ends_a_run(tmp_path):
    ev = Evaluation("within_template", tmp_path / "log.csv", folds=[0])
    env = next(ev.test_envs(ev.folds()[0]))
    env.reset()
    for k in range(1, MAX_ILLEGAL + 1):
        _, _, terminated, truncated, _ = env.step(OUTSIDE)
        assert not terminated and truncated == (k == MAX_ILLEGAL)


def test_the_protocol_fixes_what_changes_the_count(tmp_path):
    with pytest.raises(EnvError, match=r"the protocol fixes \['max_illegal'\]"):
        Evaluation("within_template", tmp_path / "l.csv", env_options={"max_illegal": 10})
    with pytest.raises(EnvError, match=r"unknown environment option\(s\) \['colour'\]"):
        Evaluation("within_template", tmp_path / "l.csv", env_options={"colour": 1})
    ev = Evaluation("within_template", tmp_path / "l.csv", folds=[0], env_options={"reward": "distance"})
    env = next(ev.test_envs(ev.folds()[0]))
    with pytest.raises(EnvError, match="reset\\(\\) takes no seed"):
        env.reset(seed=3)
    env.reset()
    with pytest.raises(EnvError, match="one episode"):
        env.reset()
    with pytest.raises(EnvError, match="not a training level"):
        ev.train_env(ev.folds()[0], ev.folds()[0].test[0])


def fold_auccess(log: pd.DataFrame) -> tuple[float, float]:
    """The fold's AUCCESS@10 (mean over levels of the mean over runs) and its standard error."""
    per_run, per_level = [], []
    for _, g in log.groupby("level"):
        runs = []
        for _, r in g.groupby("run"):
            legal = r[r["outcome"] != "illegal"].reset_index(drop=True)
            hit = legal.index[legal["outcome"] == "success"]
            runs.append(level_metrics(np.array([hit[0] + 1.0 if len(hit) else math.inf]))["auccess10"])
        per_level.append(np.mean(runs))
        per_run.append(np.array(runs) - np.mean(runs))
    n_levels = len(per_level)
    resid = np.concatenate(per_run)
    runs_per_level = len(resid) / n_levels
    se = float(np.sqrt(resid.var(ddof=1) / runs_per_level / n_levels))
    return float(np.mean(per_level)), se


@pytest.mark.slow
@pytest.mark.parametrize("setup", ["within_template", "cross_template", "generated_to_people"])
def test_random_through_the_protocol_scores_the_exact_random_row(setup, shared_levels, tmp_path):
    """Fold 0, four runs of every test level: within three standard errors of the exact row's
    fold-0 value (the committed score file), and the log verifies."""
    exact = json.loads((BOARD / f"{setup}-random.json").read_text())["folds"]["0"]["auccess10"]
    ev = Evaluation(setup, tmp_path / "random.csv", levels_dir=shared_levels, runs=4, folds=[0])
    play(RandomAgent(), ev)
    res = ev.score()
    assert res.verified and res.verification.mismatches == []
    log = pd.read_csv(tmp_path / "random.csv")
    legal = log[log["outcome"] != "illegal"].groupby(["level", "run"]).size()
    solved = log[log["outcome"] == "success"].groupby(["level", "run"]).size()
    assert ((legal == 10) | legal.index.isin(solved.index)).all()  # never cut short by illegal ones
    mean, se = fold_auccess(log)
    assert mean == pytest.approx(res.per_fold.loc[0, "auccess10"])
    assert abs(mean - exact) < 3 * se + 1e-9, (mean, exact, se)


def test_the_random_agent_keeps_its_tool_until_a_legal_placement():
    agent = RandomAgent()
    agent.begin("L", 7)
    first = agent.act(None, {})
    again = [agent.act(None, {"legal": False}) for _ in range(20)]
    assert {a["tool"] for a in again} == {first["tool"]}
    assert all(a["position"][0] % 20 == 10 and a["position"][1] % 20 == 10 for a in again)
    tools = {agent.act(None, {"legal": True})["tool"] for _ in range(60)}
    assert tools == {0, 1, 2}


AGENT_FILE = '''
import numpy as np
from virtualtools.envs import DiscreteAction


class CornerAgent:
    """Always the same grid cell, through the Discrete wrapper."""

    def __init__(self, cell=0):
        self.cell = cell
        self.trained = []

    def wrap(self, env):
        return DiscreteAction(env, grid=30)

    def train(self, fold, make_env):
        env = make_env(fold.train[0])
        env.reset(seed=0)
        self.trained.append(fold.index)

    def act(self, observation, info):
        return np.int64(self.cell)
'''


def test_vtools_baseline_plays_an_agent_of_ones_own(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "mine.py").write_text(textwrap.dedent(AGENT_FILE))
    (tmp_path / "cfg.json").write_text(json.dumps({"cell": 29}))
    runner = CliRunner()
    out = runner.invoke(app, ["baseline", "mine.py:CornerAgent", "--setup", "within_template", "--config", "cfg.json",
                              "--folds", "0,3", "--out", "corner.csv", "--json", "corner.json"])  # fmt: skip
    assert out.exit_code == 0, out.output
    rec = json.loads((tmp_path / "corner.json").read_text())
    assert rec["verified"] is True and rec["agent"] == "mine.py:CornerAgent" and rec["config"] == {"cell": 29}
    assert rec["command"] == (
        "vtools baseline mine.py:CornerAgent --setup within_template --out corner.csv --config cfg.json "
        "--folds 0,3 --json corner.json"
    )
    assert list(rec["folds"]) == ["0", "3"] and "partial" in " ".join(rec["notes"])
    log = pd.read_csv(tmp_path / "corner.csv")
    assert set(log["fold"]) == {0, 3} and set(log["x"]) == {10.0} and set(log["y"]) == {590.0}
    for spec, message in [
        ("nomodule", "module:Class"),
        ("mine.py:Nope", "has no 'Nope'"),
        ("absent.py:A", "no such file absent.py"),
        ("json:JSONDecoder", "has no act"),
    ]:
        out = runner.invoke(app, ["baseline", spec, "--setup", "within_template", "--out", "x.csv", "--folds", "0"])
        assert out.exit_code != 0 and message in out.output, (spec, out.output)


def test_load_agent_names_a_failing_import(tmp_path):
    (tmp_path / "broken.py").write_text("import not_a_module_anywhere\n")
    with pytest.raises(SubmissionError, match="importing .*broken.py failed: ModuleNotFoundError"):
        load_agent(f"{tmp_path / 'broken.py'}:Agent")
    assert isinstance(load_agent("virtualtools.benchmark.submission:RandomAgent"), RandomAgent)
    with pytest.raises(SubmissionError, match="step is a whole number"):
        load_agent("virtualtools.benchmark.submission:RandomAgent", {"step": 0})


def test_every_agent_of_vtools_run_writes_its_score_file(tmp_path, monkeypatch):
    """The guessing agent has no parameters: its score file records an empty configuration."""
    monkeypatch.chdir(tmp_path)
    out = CliRunner().invoke(app, ["baseline", "guessing", "--setup", "within_template", "--folds", "0", "--out",
                                   "g.csv", "--json", "g.json"])  # fmt: skip
    assert out.exit_code == 0, out.output
    rec = json.loads((tmp_path / "g.json").read_text())
    assert rec["config"] == {} and rec["runs"] == 1 and rec["verified"] is True
