"""The sweep runner: published columns, the same file on every executor, and resuming."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
from scenes import ball_on_shelf, sealed_ball, static_only

from virtualtools.agents import AgentError
from virtualtools.analysis.loading import read_runs
from virtualtools.experiment.runner import COLUMNS, SweepError, load_levels, run_sweep
from virtualtools.world import save_level

SMALL = {"n_init": 1, "n_sims": 2, "n_iters": 2}


@pytest.fixture(scope="module")
def level_dir(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("levels")
    save_level(ball_on_shelf(), d / "Shelf.json")
    save_level(sealed_ball(), d / "Sealed.json")
    return d


def _sweep(level_dir, out, **kw):
    return run_sweep("ssup", load_levels([level_dir]), 3, out, config=SMALL, seed=5, **kw)


def _sweep_with(level_dir, out, change):
    return run_sweep("ssup", load_levels([level_dir]), 3, out, config=SMALL | change, seed=5, resume=True)


@pytest.fixture(scope="module")
def reference(level_dir, tmp_path_factory) -> bytes:
    out = tmp_path_factory.mktemp("ref") / "runs.csv"
    assert _sweep(level_dir, out) == 6
    return out.read_bytes()


def test_rows_follow_the_published_model_files(reference, tmp_path):
    path = tmp_path / "runs.csv"
    path.write_bytes(reference)
    df = pd.read_csv(path)
    assert tuple(df.columns[:7]) == COLUMNS
    assert list(df.columns[7:]) == ["SuccessPlace", "Seed", "Simulations", "Engine"]
    for (_trial, _idx), g in df.groupby(["Trial", "Idx"]):
        assert list(g["AttemptNum"]) == list(range(len(g)))
        assert (g["TotalAttempts"] == len(g)).all()  # rows per run = TotalAttempts (M1)
        assert g["Seed"].nunique() == 1 and g["Simulations"].is_monotonic_increasing
    sealed = df[df["Trial"] == "Sealed"]
    assert (sealed["TotalAttempts"] == 11).all() and not sealed["SuccessPlace"].any()
    data = read_runs(path)
    assert data.notes == [] and sorted(data.outcomes) == ["Sealed", "Shelf"]
    assert list(data.outcomes["Sealed"].attempts) == [10, 10, 10]  # unsolved counts 10 (M2)


def test_serial_and_pool_write_the_same_file(level_dir, reference, tmp_path):
    from virtualtools.world.executors import ProcessPool

    pool = ProcessPool(2)
    try:
        _sweep(level_dir, tmp_path / "pool.csv", executor=pool)
    finally:
        pool.close()
    assert (tmp_path / "pool.csv").read_bytes() == reference


def test_ray_writes_the_same_file(level_dir, reference, tmp_path):
    pytest.importorskip("ray", reason="the Ray executor needs the [ray] extra")
    from virtualtools.world.executors import RayExecutor

    ray_ex = RayExecutor(num_cpus=2)
    try:
        _sweep(level_dir, tmp_path / "ray.csv", executor=ray_ex)
    finally:
        ray_ex.close()
    assert (tmp_path / "ray.csv").read_bytes() == reference


def test_a_killed_sweep_resumes_to_the_same_file(level_dir, reference, tmp_path):
    out = tmp_path / "runs.csv"
    cmd = [sys.executable, "-m", "virtualtools.cli", "run", "--agent", "ssup", "--levels", str(level_dir)]
    cfg = tmp_path / "small.json"
    cfg.write_text(json.dumps(SMALL))
    cmd += ["--runs", "3", "--out", str(out), "--seed", "5", "--config", str(cfg)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 300
        while time.monotonic() < deadline and proc.poll() is None:
            if out.exists() and out.read_bytes().count(b"\n") > 3:
                break
            time.sleep(0.01)
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait()
    # Whatever the kill left, cut the last run in the middle of a line, as a kill mid-write would.
    data = out.read_bytes()
    assert data.count(b"\n") > 1
    out.write_bytes(data[: len(data) - 7])
    with pytest.raises(SweepError, match="--resume"):
        _sweep(level_dir, out)
    n = _sweep(level_dir, out, resume=True)
    assert 1 <= n <= 6
    assert out.read_bytes() == reference
    assert _sweep(level_dir, out, resume=True) == 0  # nothing is run twice


def test_resuming_another_sweep_is_refused(level_dir, reference, tmp_path):
    out = tmp_path / "runs.csv"
    out.write_bytes(reference)
    (tmp_path / "runs.csv.meta.json").write_text(json.dumps({"agent": "ssup"}))
    with pytest.raises(SweepError, match="cannot resume a different sweep"):
        _sweep(level_dir, out, resume=True)


def test_trial_names_follow_the_published_data(tmp_path):
    save_level(ball_on_shelf(), tmp_path / "Launch_A.json")
    save_level(sealed_ball(), tmp_path / "Launch_B.json")
    swapped = dict(load_levels([tmp_path]))  # the default, as for the published files
    assert swapped["Launch_A"] == sealed_ball() and swapped["Launch_B"] == ball_on_shelf()
    as_named = dict(load_levels([tmp_path], launch_swap=False))
    assert as_named["Launch_A"] == ball_on_shelf() and as_named["Launch_B"] == sealed_ball()
    (tmp_path / "Launch_B.json").unlink()
    assert [t for t, _ in load_levels([tmp_path])] == ["Launch_B"]  # renamed, never duplicated


def test_a_level_the_agent_cannot_play_is_refused_before_the_sweep(tmp_path):
    save_level(static_only(), tmp_path / "Empty.json")
    with pytest.raises(AgentError, match="'Empty' has no dynamic object"):
        run_sweep("ssup", load_levels([tmp_path]), 1, tmp_path / "runs.csv")
    assert not (tmp_path / "runs.csv").exists()
    r = subprocess.run(
        [sys.executable, "-m", "virtualtools.cli", "run", "--agent", "prior_sim", "--levels", str(tmp_path)]
        + ["--runs", "1", "--out", str(tmp_path / "x.csv")],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 1 and "no dynamic object" in r.stderr  # a level error (README: 1)
    with pytest.raises(SweepError, match="nope.json: no such file or folder"):
        load_levels([tmp_path / "nope.json"])


def test_a_sweep_recorded_before_a_parameter_existed_still_resumes(level_dir, reference, tmp_path):
    # A parameter added later, at the default that reproduces the old code (counterfactual: on),
    # changes nothing.
    out = tmp_path / "runs.csv"
    out.write_bytes(reference)
    side = tmp_path / "runs.csv.meta.json"
    _sweep(level_dir, tmp_path / "fresh.csv")
    fresh = json.loads((tmp_path / "fresh.csv.meta.json").read_text())
    meta = json.loads(json.dumps(fresh))
    del meta["resolved"]["counterfactual"]
    side.write_text(json.dumps(meta))
    assert _sweep(level_dir, out, resume=True) == 0
    assert out.read_bytes() == reference
    # Asking for another value of that parameter is another sweep.
    with pytest.raises(SweepError, match="differs in \\['config', 'resolved'\\]"):
        _sweep_with(level_dir, out, {"counterfactual": False})
    # retry_counterfactuals came later too, and the old code did not retry (False); the fitted
    # configuration now retries, so a record without it is a sweep the fitted model would not
    # continue, and is refused rather than extended with other runs.
    assert fresh["resolved"]["retry_counterfactuals"] is True
    del meta["resolved"]["retry_counterfactuals"]
    meta["resolved"]["counterfactual"] = True
    side.write_text(json.dumps(meta))
    with pytest.raises(SweepError, match="differs in \\['resolved'\\]"):
        _sweep(level_dir, out, resume=True)


def test_a_sweep_records_its_versions_and_resumes_under_other_ones(level_dir, reference, tmp_path):
    # Runs do not depend on numpy or Python (docs/agents.md, "Portable runs"): the versions are
    # recorded for the reader, and a sweep started under other versions still resumes.
    import numpy as np

    out = tmp_path / "runs.csv"
    _sweep(level_dir, out)
    side = tmp_path / "runs.csv.meta.json"
    meta = json.loads(side.read_text())
    assert meta["versions"]["numpy"] == np.__version__ and meta["versions"]["engine"] == meta["engine"]
    assert set(meta["versions"]) == {"virtualtools", "engine", "numpy", "python"}
    meta["versions"] = {"virtualtools": "0.0.1", "engine": meta["engine"], "numpy": "1.26.0", "python": "3.10.0"}
    side.write_text(json.dumps(meta))
    data = out.read_bytes()
    out.write_bytes(data[: data.rfind(b"\n", 0, len(data) - 1) + 1])  # the last run's last row cut
    assert _sweep(level_dir, out, resume=True) == 1
    assert out.read_bytes() == reference
