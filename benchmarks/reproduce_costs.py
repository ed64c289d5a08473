"""What one run of each Table 1 model costs, to size ``vtools reproduce --tier quick``.

    .venv/bin/python benchmarks/reproduce_costs.py [--runs 2] [--levels Basic,Catapult,...]
        [--paramtune-levels Basic] [--dqn-steps 200]

Each model plays ``--runs`` runs on each sampled paper level, serially in this process, as the
runner plays them (seeds from ``run_seed``, up to 11 placements). Per model it prints the mean
wall time of a run on the sample and an estimate for the mean run over all 20 paper levels:

* SSUP, the ablations: the sample's seconds per imagined simulation times the committed sweep's
  (``results/paper/<model>.csv``) mean imagined simulations per run over the 20 levels;
* guessing: the sample's mean (its runs cost the same everywhere: real placements only);
* parameter tuning: its Prior + Simulator part as above, plus the sample's seconds per refit
  times the committed Prior + Simulator sweep's mean failed placements per run (each leaves a
  refit of 2,100 simulations when attempts remain);
* DQN + Updating: the sample's mean run (the bundled model), and a training step's median
  (``--dqn-steps`` steps on 4 generated levels per template of the paper's five).

It prints the load average at the start and at the end: this 2-core machine is shared, and
its speed moves with its host (docs/agents.md, "Speed").
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

import pandas as pd

from common import level_files
from virtualtools import load_level
from virtualtools.agents import play, run_seed
from virtualtools.experiment.runner import make_agent
from virtualtools.world.files import LAUNCH_SWAP

PAPER = Path(__file__).resolve().parents[1] / "results" / "paper"
FAMILY = ("ssup", "prior_sim", "prior_update", "sim_update")


def _sweep_runs(model: str) -> pd.DataFrame | None:
    """Per run of the committed sweep: imagined simulations and placements."""
    f = PAPER / f"{model}.csv"
    if not f.is_file():
        return None
    df = pd.read_csv(f, usecols=["Trial", "Idx", "TotalAttempts", "Simulations"])
    return df.groupby(["Trial", "Idx"]).agg(sims=("Simulations", "max"), total=("TotalAttempts", "max"))


def _play(name: str, level, trial: str, runs: int, agent=None, attempts: int = 11) -> tuple[list, list, list]:
    times, sims, places = [], [], []
    for i in range(runs):
        a = agent if agent is not None else make_agent(name)
        t0 = time.perf_counter()
        att = play(a, level, run_seed(0, trial, i), max_attempts=attempts)
        times.append(time.perf_counter() - t0)
        sims.append(att[-1].simulations)
        places.append(len(att))
    return times, sims, places


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=2)
    ap.add_argument("--levels", default="Basic,Catapult,Chaining,Launch_A,Unsupport")
    ap.add_argument("--paramtune-levels", default="Catapult,Chaining")
    ap.add_argument("--paramtune-attempts", type=int, default=3, help="placements per run (a refit after each failure)")
    ap.add_argument("--dqn-steps", type=int, default=200)
    ap.add_argument("--skip", default="", help="comma-separated models not to measure")
    args = ap.parse_args()
    skip = set(args.skip.split(","))
    print(f"load average at the start: {os.getloadavg()}", flush=True)
    files = level_files()
    sample = [n for n in args.levels.split(",")]
    levels = {n: load_level(files[n]) for n in sample}
    trial = {n: LAUNCH_SWAP.get(n, n) for n in sample}
    play(make_agent("guessing"), levels[sample[0]], 0, max_attempts=1)  # warm the JS worker
    per_sim: dict[str, float] = {}
    for model in [m for m in (*FAMILY, "guessing") if m not in skip or m == "prior_sim"]:
        t_all, s_all = 0.0, 0
        for n in sample:
            t, s, _ = _play(model, levels[n], trial[n], args.runs)
            t_all, s_all = t_all + sum(t), s_all + sum(s)
        mean = t_all / (len(sample) * args.runs)
        runs = _sweep_runs(model)
        if model == "guessing" or runs is None or not s_all:
            est = mean
        else:
            per_sim[model] = t_all / s_all
            est = per_sim[model] * runs.sims.mean()
        print(f"{model}: sample mean run {mean:.2f} s; estimated mean run on the 20 levels {est:.2f} s", flush=True)
    if "paramtune" not in skip:
        refit_t, refits, base_t = 0.0, 0, 0.0
        for n in args.paramtune_levels.split(","):
            lv = load_level(files[n])
            agent = make_agent("paramtune")
            t, s, p = _play("paramtune", lv, LAUNCH_SWAP.get(n, n), 1, agent, args.paramtune_attempts)
            # the refits' share: 2,100 simulations each (5 chains x 21 batches x 20)
            k = len(agent.history)
            refits += k
            refit_sims = sum(h.simulations for h in agent.history)
            base_share = (s[0] - refit_sims) * per_sim.get("prior_sim", 0.0)
            refit_t += t[0] - base_share
            base_t += base_share
            print(f"paramtune on {n}: {t[0]:.1f} s, {p[0]} placements, {k} refits", flush=True)
        ps = _sweep_runs("prior_sim")
        if refits and ps is not None:
            per_refit = refit_t / refits
            fails = (ps.total.clip(upper=11) - 1).clip(upper=10).mean()  # failed placements with attempts left
            base = per_sim.get("prior_sim", 0.0) * ps.sims.mean()
            est = base + per_refit * fails
            print(
                f"paramtune: {per_refit:.1f} s per refit; {fails:.2f} refits per run (committed Prior + Simulator); "
                f"estimated mean run on the 20 levels {est:.1f} s",
                flush=True,
            )
    if "dqn" not in skip:
        import torch

        from virtualtools.agents.dqn_train import PAPER_TEMPLATES, TrainConfig, generated_levels, train

        torch.set_num_threads(1)
        t_all = 0.0
        for n in sample:
            t, _, _ = _play("dqn", levels[n], trial[n], args.runs)
            t_all += sum(t)
        print(f"dqn: mean run {t_all / (len(sample) * args.runs):.2f} s (bundled model)", flush=True)
        tr = generated_levels(PAPER_TEMPLATES, range(4))
        stamps: list[float] = []
        cfg = TrainConfig(steps=args.dqn_steps, eps_steps=args.dqn_steps, epoch=args.dqn_steps, checkpoint_every=10**9)
        with tempfile.TemporaryDirectory() as tmp:
            train(tr, [], cfg, Path(tmp) / "model.pt", progress=lambda step, rec: stamps.append(time.perf_counter()))
        steps = [b - a for a, b in zip(stamps, stamps[1:])]
        print(f"dqn: training step median {1000 * statistics.median(steps):.0f} ms over {len(steps)} steps", flush=True)
    print(f"load average at the end: {os.getloadavg()}", flush=True)


if __name__ == "__main__":
    main()
