"""SSUP's cost on the 20 paper levels: per level, the median wall time and imagined simulations
of one run (serial, one core), the sustained imagined simulations per second, and what a full
sweep (250 runs x 20 levels) would take on this machine's cores.

    .venv/bin/python benchmarks/ssup.py [--runs 3] [--config FILE] [--workers 2]

Runs are played as the runner plays them (up to 11 placements; seeds from ``run_seed``). The
extrapolation divides the serial time by ``--workers``: runs are independent jobs, so a pool of
that size scales close to linearly when nothing else uses the cores.

Every engine request is timed in the bridge, so the table also splits each level's time into
imagined-simulation requests, legality requests and the rest (Python). With the committed sweep
(``results/paper/ssup.csv``) at hand it prints the floor its simulations put under any sweep:
each level's time in simulation requests per imagined simulation (its runs' few real placements
included) times that level's count in the sweep.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections import Counter
from pathlib import Path

import pandas as pd
from rich.console import Console
from rich.table import Table

from common import level_files
from virtualtools import load_level
from virtualtools.agents import SSUP, SSUPConfig, play, run_seed
from virtualtools.experiment.runner import load_config
from virtualtools.world import bridge
from virtualtools.world.files import LAUNCH_SWAP

SWEEP = Path(__file__).resolve().parents[1] / "results" / "paper" / "ssup.csv"
REQUEST_TIME: Counter = Counter()  # seconds per engine operation ("simulate", "legal", ...)


def _timed_requests() -> None:
    """Time every engine request of this process by operation, on the node worker and on the
    native core (whose legality checks for the prior are ``check_xy`` calls)."""
    from virtualtools.world import native

    def wrap(cls, name, op=None):
        real = getattr(cls, name)

        def timed(self, *args, **kwargs):
            t0 = time.perf_counter()
            try:
                return real(self, *args, **kwargs)
            finally:
                REQUEST_TIME[op or args[0]] += time.perf_counter() - t0

        setattr(cls, name, timed)

    wrap(bridge.Engine, "request")
    wrap(native.NativeEngine, "request")
    wrap(native.NativeEngine, "check_xy", "legal")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--config", default=None)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    cfg = SSUPConfig.from_dict(load_config(args.config)) if args.config else SSUPConfig.fitted()
    files = {k: v for k, v in level_files().items() if k != "FridgeMagnet"}
    table = Table(title=f"SSUP, {args.runs} runs per level, one core (the fitted configuration unless --config)")
    columns = ("median s/run", "median imagined sims/run", "solved", "sims/s", "sim req.", "legality", "ms/sim in req.")
    for col in ("level", *columns):
        table.add_column(col, justify="right")
    total_time = total_sims = 0.0
    medians = []
    ms_per_sim = {}
    share = Counter()
    _timed_requests()
    for name, path in files.items():
        level = load_level(path)
        play(SSUP(SSUPConfig(n_init=1, n_sims=1, n_iters=1)), level, 0, max_attempts=1)  # warm the worker
        REQUEST_TIME.clear()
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
        ms_per_sim[name] = 1000 * REQUEST_TIME["simulate"] / max(1, sum(sims))
        share.update(REQUEST_TIME)
        table.add_row(
            name,
            f"{statistics.median(times):.2f}",
            f"{statistics.median(sims):.0f}",
            f"{solved}/{args.runs}",
            f"{sum(sims) / sum(times):.0f}",
            f"{REQUEST_TIME['simulate'] / sum(times):.0%}",
            f"{REQUEST_TIME['legal'] / sum(times):.0%}",
            f"{ms_per_sim[name]:.1f}",
        )
    console = Console(width=150)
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
    sim, legal = share["simulate"] / total_time, share["legal"] / total_time
    console.print(
        f"time in imagined-simulation requests {sim:.0%}, in legality requests {legal:.0%}, "
        f"the rest (Python) {1 - sim - legal:.0%}"
    )
    if SWEEP.is_file() and not args.config:
        counts = pd.read_csv(SWEEP).groupby(["Trial", "Idx"]).Simulations.max().groupby(level=0).sum()
        # the sweep names a run by the human data's level (the Launch files swapped)
        floor = sum(ms_per_sim[n] * counts.get(LAUNCH_SWAP.get(n, n), 0) for n in files) / 1000
        console.print(
            f"the committed sweep imagines {int(counts.sum()):,} simulations; at these levels' cost per "
            f"simulation in engine requests that alone is {floor / 60:.0f} core-min, {floor / 60 / args.workers:.0f} "
            f"min on {args.workers} workers"
        )


if __name__ == "__main__":
    main()
