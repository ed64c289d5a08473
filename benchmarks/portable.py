"""What the portable numerics cost: ``virtualtools.portable`` beside the CPU-dispatched numpy,
scipy and libm functions it replaced, side by side in one process.

    .venv/bin/python benchmarks/portable.py [--runs 2] [--repeats 200]

1. Per call, on the sizes the agents use (a policy's 9 parameters, a prior batch of 64 draws,
   paramtune's 500-value likelihood): median time of each implementation and their ratio.
2. Whole SSUP runs on the 20 paper levels (serial, one core): each run played twice, once with
   the portable functions and once with numpy/scipy's swapped back into the agents' modules,
   which goes first alternating from pair to pair, after an untimed run that warms each level's
   caches; the median per-run ratio and the totals. The two play the same
   placements wherever the dispatched functions happen to round correctly (nearly always).
"""

from __future__ import annotations

import argparse
import statistics
import time
from contextlib import contextmanager

import numpy as np
import scipy.special
from rich.console import Console
from rich.table import Table

from common import level_files
from virtualtools import load_level, portable
from virtualtools.agents import SSUP, SSUPConfig, paramtune, play, policy, prior, run_seed


def _median_time(f, repeats: int) -> float:
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


@contextmanager
def dispatched():
    """The agents' modules with numpy's / scipy's functions in place of portable's."""
    shim = type("numpy_math", (), {"exp": staticmethod(np.exp), "log": staticmethod(np.log)})
    saved = (policy.portable, prior.exp, prior.ndtr, prior.ndtri, paramtune.log, paramtune.ndtr, paramtune.ndtri)
    policy.portable = shim
    prior.exp, prior.ndtr, prior.ndtri = np.exp, scipy.special.ndtr, scipy.special.ndtri
    paramtune.log, paramtune.ndtr, paramtune.ndtri = np.log, scipy.special.ndtr, scipy.special.ndtri
    try:
        yield
    finally:
        (policy.portable, prior.exp, prior.ndtr, prior.ndtri, paramtune.log, paramtune.ndtr, paramtune.ndtri) = saved


def per_call(repeats: int) -> Table:
    rng = np.random.default_rng(0)
    w9, p64, x500 = rng.normal(size=9), rng.random(64), np.abs(rng.normal(size=500)) + 0.1
    cases = [
        ("exp, 9 values (a policy's widths and weights)", lambda: portable.exp(w9), lambda: np.exp(w9)),
        ("log, 500 values (a likelihood's sds)", lambda: portable.log(x500), lambda: np.log(x500)),
        ("ndtri, 64 values (a prior batch)", lambda: portable.ndtri(p64), lambda: scipy.special.ndtri(p64)),
        ("ndtr, 64 values", lambda: portable.ndtr(p64 * 6 - 3), lambda: scipy.special.ndtr(p64 * 6 - 3)),
        ("exp, one float", lambda: portable.exp(0.3), lambda: float(np.exp(0.3))),
    ]
    table = Table(title="per call: median of repeats")
    for col in ("function", "portable µs", "numpy/scipy µs", "ratio"):
        table.add_column(col, justify="right")
    for name, new, old in cases:
        new()  # the tables, built once
        t_new, t_old = _median_time(new, repeats), _median_time(old, repeats)
        table.add_row(name, f"{t_new * 1e6:.1f}", f"{t_old * 1e6:.1f}", f"{t_new / t_old:.1f}×")
    return table


def runs(n_runs: int) -> Table:
    files = {k: v for k, v in level_files().items() if k != "FridgeMagnet"}
    cfg = SSUPConfig.fitted()
    ratios, tot_new, tot_old, same, k = [], 0.0, 0.0, 0, 0
    for name, path in files.items():
        level = load_level(path)
        # Warm the worker and the level's caches (the prior's columns, the level in the engine)
        # with a whole run that is not timed, so neither order pays for the first run.
        play(SSUP(cfg), level, run_seed(1, name, 0), max_attempts=11)
        for i in range(n_runs):
            seed = run_seed(0, name, i)
            timed = {}
            k += 1  # alternate which goes first over every timed pair, not only within a level
            for which in ("portable", "numpy") if k % 2 else ("numpy", "portable"):
                t0 = time.perf_counter()
                if which == "numpy":
                    with dispatched():
                        att = play(SSUP(cfg), level, seed, max_attempts=11)
                else:
                    att = play(SSUP(cfg), level, seed, max_attempts=11)
                timed[which] = (time.perf_counter() - t0, [(a.tool, a.position) for a in att])
            same += timed["portable"][1] == timed["numpy"][1]
            tot_new += timed["portable"][0]
            tot_old += timed["numpy"][0]
            ratios.append(timed["portable"][0] / timed["numpy"][0])
    table = Table(title=f"SSUP runs, {n_runs} per paper level, one core, both orders alternating")
    cols = ("runs", "same placements", "median ratio", "ratio IQR", "total portable s", "total numpy s", "total ratio")
    for col in cols:
        table.add_column(col, justify="right")
    q1, _, q3 = statistics.quantiles(ratios, n=4)
    table.add_row(
        str(len(ratios)),
        str(same),
        f"{statistics.median(ratios):.3f}",
        f"{q1:.3f}-{q3:.3f}",
        f"{tot_new:.1f}",
        f"{tot_old:.1f}",
        f"{tot_new / tot_old:.3f}",
    )
    return table


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=2, help="SSUP runs per paper level (each played twice)")
    ap.add_argument("--repeats", type=int, default=200)
    args = ap.parse_args()
    console = Console()
    console.print(per_call(args.repeats))
    console.print(runs(args.runs))


if __name__ == "__main__":
    main()
