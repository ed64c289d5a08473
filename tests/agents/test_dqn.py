"""DQN + Updating (S3): the network's shapes, a tiny training run on CPU, the agent in the runner.

Everything here needs PyTorch (the ml extra) and is skipped without it; the tests that the
package never imports torch, and says how to get it, are in test_dqn_optional.py.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

torch = pytest.importorskip("torch", reason="PyTorch is not installed (the ml extra: pip install -e '.[ml]')")

from virtualtools.agents import AgentError  # noqa: E402
from virtualtools.agents.dqn import (  # noqa: E402
    BUNDLED,
    DQNAgent,
    QNet,
    cell_positions,
    draw,
    greedy,
    level_input,
    load_checkpoint,
    save_checkpoint,
)
from virtualtools.agents.dqn_figures import plot_training  # noqa: E402
from virtualtools.agents.dqn_train import TrainConfig, batch_loss, train  # noqa: E402
from virtualtools.envs.levels import SUITE_DIR  # noqa: E402
from virtualtools.experiment.runner import COLUMNS, load_levels, run_sweep  # noqa: E402
from virtualtools.world import load_level  # noqa: E402

LEVELS = ("TwinShafts_A", "Tower_A")


@pytest.fixture(scope="module")
def levels():
    return [load_level(SUITE_DIR / f"{n}.json") for n in LEVELS]


def test_forward_pass_has_the_shapes_of_s3():
    net = QNet()
    q_tool, q_pos = net(torch.zeros(2, 3, 90, 90), torch.zeros(2, 3, 3, 30, 30))
    assert q_tool.shape == (2, 3) and q_pos.shape == (2, 400)
    convs = [m for m in net.screen if isinstance(m, torch.nn.Conv2d)]
    assert [c.out_channels for c in convs] == [32, 64, 32, 16]
    assert [c.kernel_size[0] for c in convs] == [8, 4, 3, 2]
    convs = [m for m in net.tool if isinstance(m, torch.nn.Conv2d)]
    assert [c.out_channels for c in convs] == [12, 24, 12, 3]
    assert [c.kernel_size[0] for c in convs] == [3, 4, 3, 2]
    for head, n_out in ((net.tool_head, 3), (net.pos_head, 400)):
        lin = [m for m in head if isinstance(m, torch.nn.Linear)]
        assert [(m.out_features) for m in lin] == [100, n_out]  # 2-layer MLP, 100 hidden units


def test_level_input_uses_the_raster_and_the_grid(levels):
    inp = level_input(levels[0])
    assert inp.screen.shape == (3, 90, 90) and inp.screen.dtype == np.uint8
    assert inp.tools.shape == (3, 3, 30, 30) and inp.legal.shape == (3, 400)
    assert inp.legal.any() and not inp.legal.all()  # some cells are inside objects
    cells = cell_positions(levels[0])
    assert tuple(cells[0]) == (15.0, 15.0) and tuple(cells[21]) == (45.0, 45.0)
    t, c = greedy(np.array([0.0, 1.0, 0.5]), np.arange(400.0), inp.legal)
    assert inp.legal[t, c]


@pytest.fixture(scope="module")
def tiny(levels, tmp_path_factory):
    out = tmp_path_factory.mktemp("dqn") / "tiny.pt"
    cfg = TrainConfig(steps=300, eps_steps=200, epoch=100, checkpoint_every=150, buffer=1000, seed=3)
    torch.set_num_threads(1)
    return out, cfg, train(levels, levels[:1], cfg, out)


@pytest.mark.slow
def test_a_tiny_training_run_lowers_the_loss(tiny):
    out, cfg, res = tiny
    rows = res["replay"]
    assert len(rows) == 300
    torch.manual_seed(cfg.seed)
    untrained = QNet()  # the network training started from (same seed)
    with torch.no_grad():
        before = float(batch_loss(untrained, res["inputs"], rows))
        after = float(batch_loss(res["net"], res["inputs"], rows))
    assert after < 0.8 * before, (before, after)


@pytest.mark.slow
def test_training_writes_checkpoints_logs_and_a_plot(tiny, tmp_path):
    out, cfg, res = tiny
    assert out.exists() and out.with_name("tiny.step150.pt").exists()
    log = pd.read_csv(res["log"])
    assert list(log["step"]) == [100, 200, 300] and {"reward_TwinShafts", "reward_Tower"} <= set(log.columns)
    val = pd.read_csv(res["val"])
    assert list(val["step"]) == [150, 300] and val["all"].between(0, 1).all()
    net, info = load_checkpoint(out)
    assert info["steps_done"] == 300 and info["train"]["lr"] == 2.5e-4 and info["train"]["batch_size"] == 32
    png = plot_training(res["log"], res["val"], tmp_path / "curve.png")
    assert png.stat().st_size > 1000


def test_checkpoint_errors_name_the_file(tmp_path):
    with pytest.raises(AgentError, match="no such DQN checkpoint"):
        load_checkpoint(tmp_path / "none.pt")
    bad = tmp_path / "bad.pt"
    bad.write_text("not torch")
    with pytest.raises(AgentError, match="bad.pt: not a DQN checkpoint"):
        load_checkpoint(bad)
    save_checkpoint(tmp_path / "ok.pt", QNet(), {"label": "test"})
    assert load_checkpoint(tmp_path / "ok.pt")[1] == {"label": "test"}
    with pytest.raises(AgentError, match="unknown DQN parameter"):
        DQNAgent.from_config({"lr": 1})
    with pytest.raises(AgentError, match="exclude_last must be true or false"):
        DQNAgent.from_config({"exclude_last": "yes"})


@pytest.mark.slow
def test_dqn_runs_through_the_runner(tiny, tmp_path):
    out, _, _ = tiny
    d = tmp_path / "levels"
    d.mkdir()
    for n in LEVELS:
        (d / f"{n}.json").write_text((SUITE_DIR / f"{n}.json").read_text())
    runs = tmp_path / "runs.csv"
    n = run_sweep("dqn", load_levels([d]), 2, runs, config={"model": str(out)}, seed=4, attempts=3)
    assert n == 4
    df = pd.read_csv(runs)
    assert tuple(df.columns[:7]) == COLUMNS and set(df["Trial"]) == set(LEVELS)
    assert (df["Simulations"] == 0).all()  # the DQN imagines nothing
    again = tmp_path / "again.csv"
    run_sweep("dqn", load_levels([d]), 2, again, config={"model": str(out)}, seed=4, attempts=3)
    assert again.read_bytes() == runs.read_bytes()  # seeded


@pytest.mark.skipif(not BUNDLED.exists(), reason="no bundled checkpoint in this checkout")
def test_the_bundled_checkpoint_is_labelled_as_brief():
    _, info = load_checkpoint(BUNDLED)
    assert "brief" in info["label"] and info["steps_done"] < 150_000


def test_fig9b_groups_models_by_training_regime(tmp_path):
    from virtualtools.agents.dqn_figures import plot_regimes, regime_accuracy

    ck = {
        "basic": {"templates": ["Basic"], "validation": {"Basic": 0.8, "Table": 0.1, "all": 0.45}},
        "table": {"templates": ["Table"], "validation": {"Basic": 0.2, "Table": 0.6}},
        "all": {"templates": ["Basic", "Table"], "validation": {"Basic": 0.5, "Table": 0.3}},
    }
    acc = regime_accuracy(ck)
    assert acc == {
        "Basic": {"within": 0.8, "across": 0.2, "all": 0.5},
        "Table": {"within": 0.6, "across": 0.1, "all": 0.3},
    }
    assert plot_regimes(ck, tmp_path / "b.png").stat().st_size > 1000
    with pytest.raises(AgentError, match="no checkpoint has validation"):
        plot_regimes({"x": {"templates": ["Basic"]}}, tmp_path / "c.png")


def test_updating_moves_the_policy_towards_rewarded_placements(levels):
    from virtualtools.agents.dqn import policy, reinforce

    inp = level_input(levels[0])
    torch.manual_seed(0)
    net = QNet()
    p_t, p_c = policy(net, inp, 0.1)
    assert np.isclose(p_t.sum(), 1) and np.allclose(p_c.sum(axis=1), 1)
    assert (p_c[~inp.legal] == 0).all()  # illegal cells are never drawn
    t = int(np.argmax(p_t))
    c = int(np.flatnonzero(inp.legal[t])[0])
    for r, sign in ((-1.0, -1), (1.0, 1)):
        n = QNet()
        n.load_state_dict(net.state_dict())
        reinforce(n, torch.optim.SGD(n.parameters(), lr=0.01), inp, t, c, r, 0.1)
        q_t, q_c = policy(n, inp, 0.1)
        assert np.sign(q_t[t] * q_c[t, c] - p_t[t] * p_c[t, c]) == sign


def test_a_draw_never_returns_the_excluded_action():
    rng = np.random.default_rng(0)
    legal = np.ones((3, 4), bool)
    p_tool = np.array([0.9, 0.05, 0.05])
    p_cells = np.array([[0.997, 0.001, 0.001, 0.001]] * 3)
    draws = [draw(p_tool, p_cells, legal, (0, 0), rng) for _ in range(300)]
    assert (0, 0) not in draws
    # The rest keeps its proportions: here the same cell with another tool (97 % of the mass left).
    assert draws.count((1, 0)) + draws.count((2, 0)) > 0.9 * len(draws)
    free = [draw(p_tool, p_cells, legal, None, rng) for _ in range(300)]
    assert free.count((0, 0)) > 0.8 * len(free)
    # All the policy's mass on the excluded action (rounded to zero elsewhere): uniform over the rest.
    only = np.zeros((3, 4))
    only[0, 0] = 1.0
    rest = {draw(np.array([1.0, 0, 0]), only, legal, (0, 0), rng) for _ in range(200)}
    assert (0, 0) not in rest and len(rest) > 5
    # One legal action in all: it is repeated rather than nothing drawn.
    single = np.zeros((3, 4), bool)
    single[0, 0] = True
    assert draw(np.array([1.0, 0, 0]), only, single, (0, 0), rng) == (0, 0)


def test_a_run_never_places_the_action_it_has_just_tried(levels):
    from virtualtools.agents.base import play

    agent = DQNAgent.from_config({})  # the bundled checkpoint
    later = 0
    for seed in range(6):
        attempts = play(agent, levels[0], seed=seed, max_attempts=6)
        pairs = list(zip(attempts, attempts[1:]))
        later += len(pairs)
        assert all((a.tool, a.position) != (b.tool, b.position) for a, b in pairs)
    assert later >= 10  # the level is not solved at once, so the rule was exercised


def test_a_run_learns_on_a_copy(levels):
    from virtualtools.agents.base import play

    agent = DQNAgent.from_config({})  # the bundled checkpoint
    before = {k: v.clone() for k, v in agent.net.state_dict().items()}
    attempts = play(agent, levels[0], seed=5, max_attempts=3)
    assert 1 <= len(attempts) <= 3
    assert all(torch.equal(before[k], v) for k, v in agent.net.state_dict().items())
    assert play(DQNAgent.from_config({}), levels[0], seed=5, max_attempts=3) == attempts


@pytest.mark.slow
def test_train_dqn_command_writes_the_model_logs_and_plot(tmp_path):
    import os
    import subprocess
    import sys

    env = {**os.environ, "VIRTUALTOOLS_CACHE_DIR": str(tmp_path / "cache")}
    out = tmp_path / "m.pt"
    cmd = [sys.executable, "-m", "virtualtools.cli", "train-dqn", "--out", str(out), "--templates", "Basic"]
    small = ["--train-levels", "1", "--val-levels", "1", "--val-start", "1", "--steps", "40", "--epoch", "20"]
    r = subprocess.run(cmd + small + ["--checkpoint-every", "20"], env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    for name in ("m.pt", "m.step20.pt", "m.log.csv", "m.val.csv", "m.png"):
        assert (tmp_path / name).exists(), name
    assert load_checkpoint(out)[1]["templates"] == ["Basic"]
    # A finished training has nothing to resume; one stopped after its step-20 checkpoint
    # continues from it with --resume.
    r = subprocess.run(cmd + small + ["--resume"], env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode == 1 and "is a finished training" in " ".join(r.stderr.split())
    out.unlink()
    r = subprocess.run(cmd + small + ["--resume"], env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    assert load_checkpoint(out)[1]["steps_done"] == 40
    assert list(pd.read_csv(tmp_path / "m.log.csv")["step"]) == [20, 40]  # the row after the checkpoint again
    r = subprocess.run(cmd + small + ["--device", "tpu"], env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "--device is cpu, cuda" in r.stderr


@pytest.mark.slow
def test_a_stopped_training_resumed_from_its_checkpoint_is_the_uninterrupted_one(levels, tmp_path):
    """A step checkpoint carries the optimiser, the replay buffer (here wrapped round) and the
    random streams, and the checkpoint falls mid-epoch: resuming from it gives the network an
    uninterrupted training gives, bit for bit, and the same logs."""
    import shutil

    cfg = TrainConfig(steps=60, eps_steps=40, epoch=10, checkpoint_every=25, buffer=20, seed=5)
    torch.set_num_threads(1)
    whole = train(levels, levels[:1], cfg, tmp_path / "whole" / "m.pt")
    stopped = tmp_path / "stopped"
    stopped.mkdir()

    # A run killed at step 55: its step-25 and step-50 checkpoints and its logs up to then.
    def stop(step, rec):
        if step == 55:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        train(levels, levels[:1], cfg, stopped / "m.pt", progress=stop)
    assert not (stopped / "m.pt").exists() and (stopped / "m.step50.pt").exists()
    (stopped / "m.step50.pt").unlink()  # resume from the earlier one: more to play again
    resumed = train(levels, levels[:1], cfg, stopped / "m.pt", init=stopped / "m.step25.pt")
    for (k, a), b in zip(whole["net"].state_dict().items(), resumed["net"].state_dict().values()):
        assert torch.equal(a, b), k
    assert np.array_equal(whole["replay"], resumed["replay"])
    for name in ("m.log.csv", "m.val.csv"):
        a = pd.read_csv(tmp_path / "whole" / name).drop(columns="seconds", errors="ignore")
        b = pd.read_csv(stopped / name).drop(columns="seconds", errors="ignore")
        pd.testing.assert_frame_equal(a, b)
    assert list(pd.read_csv(stopped / "m.log.csv")["step"]) == [10, 20, 30, 40, 50, 60]
    # A finished model carries no training state (it stays small); from it, or from another
    # configuration, only the weights and the step count go on.
    shutil.copy(stopped / "m.step25.pt", tmp_path / "other.pt")
    other = train(levels, levels[:1], replace(cfg, buffer=15), tmp_path / "o.pt", init=tmp_path / "other.pt")
    assert len(other["replay"]) == 15 and load_checkpoint(tmp_path / "o.pt")[1]["steps_done"] == 60
    assert not all(torch.equal(a, b) for a, b in zip(whole["net"].parameters(), other["net"].parameters()))
    assert set(torch.load(stopped / "m.pt", weights_only=True)) == {"format", "grid", "state_dict", "info"}


@pytest.mark.slow
def test_training_continues_from_a_checkpoint(tiny, levels, tmp_path):
    import shutil

    out, cfg, res = tiny
    for src in (out, res["log"], res["val"]):
        shutil.copy(src, tmp_path / src.name)
    more = TrainConfig(steps=360, eps_steps=200, epoch=30, checkpoint_every=1000, buffer=1000, seed=3)
    again = train(levels, levels[:1], more, tmp_path / out.name, init=tmp_path / out.name)
    assert len(again["replay"]) == 60  # steps 301..360
    assert list(pd.read_csv(again["log"])["step"]) == [100, 200, 300, 330, 360]
    assert load_checkpoint(tmp_path / out.name)[1]["steps_done"] == 360
    with pytest.raises(AgentError, match="already trained for 360 steps"):
        train(levels, levels[:1], more, tmp_path / "x.pt", init=tmp_path / out.name)
