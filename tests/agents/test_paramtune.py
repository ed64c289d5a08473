"""The parameter-tuning model (S4): the MH sampler recovers a density the observation was made
with, and the agent plays through the runner."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scenes import ball_on_shelf

from handmade import make_level
from virtualtools.agents import AgentError
from virtualtools.agents.base import play
from virtualtools.agents.paramtune import (
    Likelihood,
    ParamTune,
    TuneConfig,
    _log_mass,
    infer,
    log_likelihood,
    positions,
    propose,
    psi_keys,
    psi_values,
    split_config,
    with_psi,
)
from virtualtools.experiment.runner import COLUMNS, load_levels, run_sweep
from virtualtools.world import NoiseModel, Path, save_level, simulate

RAMP = {"type": "Poly", "color": "black", "density": 0, "vertices": [[1, 1], [1, 300], [250, 1]]}
ACTION = ("obj1", (500.0, 12.0))  # the tool out of the way, on the floor


def ramp_level(block_density: float):
    """A ball rolls down a ramp into a block on the floor: how far the block slides depends on
    its density (mass against the ball's)."""
    return make_level(
        {
            "Ramp": RAMP,
            "Ball": {"type": "Ball", "color": "red", "density": 1, "radius": 15, "position": [40, 280]},
            "Block": {
                "type": "Poly",
                "color": "blue",
                "density": block_density,
                "vertices": [[262, 1], [262, 41], [302, 41], [302, 1]],
            },
            "Goal": {"type": "Goal", "color": "green", "vertices": [[560, 1], [560, 40], [598, 40], [598, 1]]},
        },
        {"type": "SpecificInGoal", "goal": "Goal", "obj": "Block", "duration": 1},
    )


@pytest.mark.slow
def test_mh_recovers_the_density_the_observation_was_made_with():
    # The model believes density 1 (its prior's centre); the world's block has 1.4. The paper's
    # settings: 5 chains, 20 iterations, 5 burn-in, 20 noisy simulations per psi, 50 times.
    believed, true = ramp_level(1.0), ramp_level(1.4)
    observed = simulate(true, *ACTION, path=True).path
    cfg = TuneConfig()
    keys = [("Block", "density")]
    lik = Likelihood(believed, ACTION, observed, keys, cfg, NoiseModel.paper())
    post = infer(lik, psi_values(believed, keys), psi_values(believed, keys), cfg, np.random.default_rng(0))
    assert post.samples.shape == (5, 15, 1)
    assert post.simulations == (1 + 20) * 5 * 20
    assert abs(post.mean[0] - 1.4) < 0.15  # stated tolerance: within 0.15 of the truth (prior at 1.0)
    assert 0 < post.acceptance < 1
    # Seeded: the same generator gives the same chains.
    lik2 = Likelihood(believed, ACTION, observed, keys, cfg, NoiseModel.paper())
    again = infer(lik2, psi_values(believed, keys), psi_values(believed, keys), cfg, np.random.default_rng(0))
    assert np.array_equal(again.samples, post.samples)


def test_psi_is_per_dynamic_object_and_edits_the_level():
    level = ramp_level(1.0)
    keys = psi_keys(level)
    assert keys == [(o, p) for o in ("Ball", "Block") for p in ("density", "friction", "elasticity")]
    vals = psi_values(level, keys)
    assert list(vals) == [1.0, 0.5, 0.5, 1.0, 0.5, 0.5]  # the world defaults where omitted
    edited = with_psi(level, keys, vals + 0.1)
    assert np.allclose(psi_values(edited, keys), vals + 0.1)
    assert edited.objects["Ramp"] == level.objects["Ramp"]


def test_proposals_stay_in_bounds_and_the_hastings_ratio_uses_their_mass():
    rng = np.random.default_rng(3)
    lo, hi = np.array([0.0, 1e-4]), np.array([1.0, 10.0])
    x = np.array([0.02, 0.01])
    y = np.array([propose(x, 0.14, lo, hi, rng) for _ in range(2000)])
    assert (y >= lo).all() and (y <= hi).all()
    assert abs(y[:, 0].mean() - 0.02) > 0.05  # truncation at 0 pushes the draws up
    # Near a bound the truncated Gaussian keeps about half its mass.
    assert np.isclose(np.exp(_log_mass(np.array([0.0]), 0.14, np.array([0.0]), np.array([1.0]))), 0.5, atol=1e-6)


def test_likelihood_and_positions_hold_the_last_pose():
    path = Path({"A": np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 0.0]])})
    assert positions(path, ["A"], np.array([1, 5])).tolist() == [[[1.0, 2.0], [1.0, 2.0]]]
    sims = np.zeros((4, 1, 2, 2))
    obs = np.zeros((1, 2, 2))
    # All simulations agree: the sd is the floor, and the observation at the mean is the peak.
    assert log_likelihood(obs, sims, 5.0) > log_likelihood(obs + 3.0, sims, 5.0)


def test_config_is_split_and_checked():
    base, tune = split_config({"n_sims": 2, "mh_chains": 2, "properties": ["density"]})
    assert base.n_sims == 2 and tune.mh_chains == 2 and tune.properties == ("density",)
    with pytest.raises(AgentError, match="mh_burn_in"):
        TuneConfig(mh_iterations=3, mh_burn_in=3)
    with pytest.raises(AgentError, match="properties"):
        TuneConfig(properties=("mass",))
    with pytest.raises(AgentError, match="unknown SSUP parameter"):
        split_config({"chains": 5})


TINY = {"n_init": 1, "n_sims": 2, "n_iters": 2, "mh_chains": 2, "mh_iterations": 2, "mh_burn_in": 1, "mh_sims": 2}


def test_the_agent_refits_after_failures_and_is_seeded():
    base, tune = split_config(TINY)
    agent = ParamTune(base, tune)
    a = play(agent, ball_on_shelf(), seed=11, max_attempts=3)
    fits = list(agent.history)
    b = play(ParamTune(base, tune), ball_on_shelf(), seed=11, max_attempts=3)
    assert a == b
    failures = sum(1 for x in a[:-1] if not x.success)
    assert len(fits) == failures
    for f in fits:
        assert f.samples.shape == (2, 1, 3)  # one dynamic object, three properties


def test_paramtune_runs_through_the_runner(tmp_path):
    save_level(ball_on_shelf(), tmp_path / "Shelf.json")
    out = tmp_path / "runs.csv"
    n = run_sweep("paramtune", load_levels([tmp_path]), 2, out, config=TINY, seed=1, attempts=2)
    assert n == 2
    df = pd.read_csv(out)
    assert tuple(df.columns[:7]) == COLUMNS
    assert set(df["Trial"]) == {"Shelf"} and df["Idx"].nunique() == 2


def test_a_pool_computes_the_same_likelihoods_as_this_process():
    from virtualtools.world.executors import ProcessPool

    level = ramp_level(1.0)
    observed = simulate(ramp_level(1.4), *ACTION, path=True).path
    cfg = TuneConfig(mh_sims=3)
    keys = [("Block", "density")]
    psis = np.array([[0.9], [1.2], [1.5]])
    serial = Likelihood(level, ACTION, observed, keys, cfg, NoiseModel.paper())(psis, np.random.default_rng(2))
    pool = ProcessPool(2)
    try:
        lik = Likelihood(level, ACTION, observed, keys, cfg, NoiseModel.paper(), executor=pool)
        pooled = lik(psis, np.random.default_rng(2))
    finally:
        pool.close()
    assert np.array_equal(serial, pooled) and lik.simulations == 9


def test_the_refit_batched_on_a_pool_writes_the_serial_file(tmp_path):
    """The refit's batches (chains x mh_sims) spread over a pool's workers while the runs are
    played in this process (the runner's ``inner``): the same file as a serial sweep."""
    from virtualtools.world.executors import ProcessPool

    save_level(ball_on_shelf(), tmp_path / "Shelf.json")
    levels = load_levels([tmp_path / "Shelf.json"])
    run_sweep("paramtune", levels, 2, tmp_path / "serial.csv", config=TINY, seed=1, attempts=3)
    pool = ProcessPool(2)
    try:
        run_sweep("paramtune", levels, 2, tmp_path / "pool.csv", config=TINY, seed=1, attempts=3, inner=pool)
    finally:
        pool.close()
    serial = (tmp_path / "serial.csv").read_bytes()
    assert serial.count(b"\n") > 3  # some run failed a placement, so a refit ran
    assert (tmp_path / "pool.csv").read_bytes() == serial
