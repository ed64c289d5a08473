"""SSUP's cost on the 20 paper levels: per level, the median wall time and imagined simulations
of one run (serial, one core), the sustained imagined simulations per second, and what a full
sweep (250 runs x 20 levels) would take on this machine's cores.

    .venv/bin/python benchmarks/ssup.py [--runs 3] [--config FILE] [--workers 2]

Runs are played as the runner plays them (up to 11 placements; seeds from ``run_seed``). The
extrapolation divides the serial time by ``--workers``: runs are independent jobs, so a pool of
that size scales close to linearly when nothing else uses the cores.
"""

from __future__ import annotations

import argparse
import statistics
import time

from rich.console import Console
from rich.table import Table

from common import level_files
from virtualtools import load_level
from virtualtools.agents import SSUP, SSUPConfig, play, run_seed
from virtualtools.experiment.runner import load_config


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--config", default=None)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    cfg = SSUPConfig.from_dict(load_config(args.config)) if args.config else SSUPConfig.fitted()
    files = {k: v for k, v in level_files().items() if k != "FridgeMagnet"}
    table = Table(title=f"SSUP, {args.runs} runs per level, one core (the fitted configuration unless --config)")
    for col in ("level", "median s/run", "median imagined sims/run", "solved", "sims/s"):
        table.add_column(col, justify="right")
    total_time = total_sims = 0.0
    medians = []
    for name, path in files.items():
        level = load_level(path)
        play(SSUP(SSUPConfig(n_init=1, n_sims=1, n_iters=1)), level, 0, max_attempts=1)  # warm the worker
        times, sims, solved = [], [], 0
        for i in range(args.runs):
            t0 = time.perf_counter()
            att = play(SSUP(cfg), level, run_seed(0, name, i), max_attempts=11)
            times.append(time.perf_counter() - t0)
            # imagined simulations of the whole run: those before the last placement, plus the
            # counterfactuals after it if it failed (bounded by the next attempt's count: none)
            sims.append(att[-1].simulations)
            solved += any(a.success for a in att[:10])
        total_time += sum(times)
        total_sims += sum(sims)
        medians.append(statistics.median(times))
        table.add_row(
            name,
            f"{statistics.median(times):.2f}",
            f"{statistics.median(sims):.0f}",
            f"{solved}/{args.runs}",
            f"{sum(sims) / sum(times):.0f}",
        )
    console = Console()
    console.print(table)
    sweep = sum(medians) * 250 / args.workers
    console.print(
        f"sustained: {total_sims / total_time:.0f} imagined simulations per second of run time (one core); "
        f"mean run {total_time / (len(files) * args.runs):.2f} s"
    )
    console.print(
        f"full sweep, 250 runs x {len(files)} levels on {args.workers} workers: about {sweep / 60:.0f} min "
        f"(from the per-level medians; {sum(times) and total_time * 250 / args.runs / args.workers / 60:.0f} min "
        "from the means)"
    )


if __name__ == "__main__":
    main()
