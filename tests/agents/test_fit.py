"""vtools fit on a cheap objective: two bundled levels, people made of the model's own runs, a
few runs per level. A search killed with SIGKILL and resumed ends as an uninterrupted one; the
executor does not change it; a changed plan is refused."""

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

from virtualtools.experiment.fit import FitError, Search, check_fidelities, parse_params, people_from_runs
from virtualtools.experiment.runner import load_levels, run_sweep
from virtualtools.levels import SUITE_DIR

LEVELS = [SUITE_DIR / "Bridge_A.json", SUITE_DIR / "Nudge_A.json"]
BASE = {"n_init": 1, "n_sims": 1, "n_iters": 2}  # a cheap SSUP: a run takes well under a second
VTOOLS = Path(sys.executable).with_name("vtools")


@pytest.fixture(scope="module")
def people(tmp_path_factory) -> Path:
    """People's file made of 6 runs per level of the cheap SSUP with threshold 0.5 (seed 1)."""
    d = tmp_path_factory.mktemp("people")
    run_sweep("ssup", load_levels(LEVELS), 6, d / "truth.csv", config={**BASE, "threshold": 0.5}, seed=1)
    return people_from_runs(d / "truth.csv", d / "people.csv")


def fit_cmd(out: Path, people: Path, *extra: str) -> list[str]:
    (out.parent / "base.json").write_text(json.dumps(BASE))
    levels = [w for p in LEVELS for w in ("--levels", str(p))]
    return [str(VTOOLS), "fit", *levels, "--humans", str(people), "--out", str(out), "--params", "threshold,epsilon",
            "--budget", "6", "--fidelities", "2,4", "--eta", "2", "--config", str(out.parent / "base.json"), *extra]  # fmt: skip


def test_parameters_and_fidelities_are_checked(people, tmp_path):
    assert parse_params(None)[:3] == ["n_init", "n_sims", "n_iters"] and parse_params("epsilon, threshold") == [
        "epsilon",
        "threshold",
    ]
    with pytest.raises(FitError, match=r"unknown parameter\(s\) \['tau'\]"):
        parse_params("tau,epsilon")
    with pytest.raises(FitError, match="increasing"):
        check_fidelities([8, 8])
    with pytest.raises(FitError, match="both fitted and fixed"):
        Search("ssup", load_levels(LEVELS), people, tmp_path, params=["n_init"], base=BASE)
    with pytest.raises(FitError, match="fits ssup"):
        Search("guessing", load_levels(LEVELS), people, tmp_path, params=["epsilon"])


@pytest.mark.slow
def test_a_killed_search_resumes_to_the_uninterrupted_result_on_any_executor(people, tmp_path):
    whole = tmp_path / "whole" / "out"
    whole.parent.mkdir()
    r = subprocess.run(fit_cmd(whole, people), capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    expected = pd.read_csv(whole / "search.csv")
    assert len(expected) == 6 and set(expected["state"]) == {"complete", "pruned"}
    fitted = json.loads((whole / "fitted.json").read_text())
    assert fitted["parameters"]["n_init"] == 1 and 0.3 <= fitted["parameters"]["threshold"] <= 1.0
    assert set(json.loads((whole / "noise.json").read_text())) <= {"2", "4"} and (whole / "search.png").is_file()

    killed = tmp_path / "killed" / "out"
    killed.parent.mkdir()
    proc = subprocess.Popen(fit_cmd(killed, people), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)  # fmt: skip
    deadline = time.monotonic() + 300
    while not (killed / "trials" / "t0003.csv").exists():  # the fourth candidate has begun to play
        assert proc.poll() is None and time.monotonic() < deadline, "the search ended before it could be killed"
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not (killed / "search.csv").exists()
    again = subprocess.run(fit_cmd(killed, people), capture_output=True, text=True, timeout=600)
    assert again.returncode == 1 and "--resume" in again.stderr  # a second start without --resume is refused
    resumed = subprocess.run(fit_cmd(killed, people, "--resume"), capture_output=True, text=True, timeout=600)
    assert resumed.returncode == 0, resumed.stderr
    pd.testing.assert_frame_equal(pd.read_csv(killed / "search.csv"), expected)

    pooled = tmp_path / "pooled" / "out"
    pooled.parent.mkdir()
    r = subprocess.run(fit_cmd(pooled, people, "--executor", "2"), capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    pd.testing.assert_frame_equal(pd.read_csv(pooled / "search.csv"), expected)

    changed = subprocess.run([*fit_cmd(whole, people, "--resume"), "--seed", "3"], capture_output=True, text=True)
    assert changed.returncode == 1 and "cannot resume a different search (differs in ['seed']" in changed.stderr
