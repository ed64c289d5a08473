"""``vtools explain``: one SSUP run told as Figs. 3-4 tell it, and exactly the run a sweep writes."""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

from PIL import Image

from virtualtools.agents.explain import explain
from virtualtools.agents.ssup import SSUPConfig
from virtualtools.experiment.runner import load_levels, run_sweep

DROP = Path(__file__).resolve().parents[2] / "docs" / "examples" / "drop.json"
QUICK = {"n_init": 2, "n_iters": 3, "threshold": 0.99}  # a few placements, quickly


def test_explain_replays_the_run_a_sweep_writes_and_records_its_thoughts(tmp_path):
    levels = load_levels([DROP])
    run_sweep("ssup", levels, 3, tmp_path / "r.csv", config=QUICK, seed=7)
    with open(tmp_path / "r.csv") as f:
        rows = [r for r in csv.DictReader(f) if r["Idx"] == "2"]
    cfg = SSUPConfig.from_dict(SSUPConfig.fitted().to_dict() | QUICK)
    expl = explain(levels[0][1], "drop", seed=7, run=2, config=cfg)
    assert [(s.action[0], repr(s.action[1][0]), repr(s.action[1][1])) for s in expl.steps] == [
        (r["Tool"], r["PosX"], r["PosY"]) for r in rows
    ]
    assert len(expl.init) == 2 * 3 and expl.start is not None
    for step in expl.steps:
        assert step.policy_before is not None and 1 <= len(step.proposals) <= 3
        assert step.why and step.simulations >= 0
        if not step.success and step.index < len(expl.steps):
            assert step.policy_after is not None and len(step.counterfactuals) <= 2


def test_the_command_draws_the_run_and_animates_it(tmp_path):
    out = tmp_path / "drop.png"
    r = subprocess.run(
        [sys.executable, "-m", "virtualtools.cli", "explain", "--level", str(DROP), "--out", str(out), "--gif"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert r.returncode == 0, r.stderr
    assert "placement 1:" in r.stdout
    assert Image.open(out).size[0] > 600
    gif = Image.open(out.with_suffix(".gif"))
    assert gif.n_frames > 5
    r = subprocess.run(
        [sys.executable, "-m", "virtualtools.cli", "explain", "--level", str(DROP), "--agent", "dqn"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2 and "explain plays SSUP and its ablations" in r.stderr
