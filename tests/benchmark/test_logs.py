"""An attempt log written from a real environment's steps scores like any other."""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd

from virtualtools.benchmark import AttemptLog, Fold, load_setups, score_log
from virtualtools.envs import DiscreteAction, ToolsAttemptsEnv


def test_env_steps_become_a_log_that_scores(tmp_path):
    real = load_setups()
    fold = Fold("within_template", 0, ("Basic_0",), ("Basic_2",))
    small = dataclasses.replace(real, folds={"within_template": (fold,)})
    env = DiscreteAction(ToolsAttemptsEnv(level=small.level("Basic_2")))
    env.action_space.seed(0)
    with AttemptLog(tmp_path / "log.csv", "within_template") as log:
        for run in range(2):
            env.reset(seed=run)
            done = False
            while not done:
                _, _, terminated, truncated, info = env.step(env.action_space.sample())
                log.add_step(0, "Basic_2", info, run=run)
                done = terminated or truncated
    df = pd.read_csv(tmp_path / "log.csv")
    legal = df[df["outcome"] != "illegal"]
    assert (df["outcome"] == "illegal").any()  # a 20 x 20 grid hits objects: those rows are kept
    assert legal.groupby("run")["attempt"].apply(list).map(lambda a: a == list(range(1, len(a) + 1))).all()
    res = score_log(tmp_path / "log.csv", small, "within_template")
    solved = legal.groupby("run")["outcome"].apply(lambda o: (o == "success").any()).mean()
    assert res.per_fold.loc[0, "solved10"] == solved
    assert np.isfinite(res.per_fold.loc[0, "auccess10"])
