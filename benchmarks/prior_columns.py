"""The object prior's column cache in a sweep: SSUP runs played in the runner's order (run i of
every paper level before run i + 1), with the cache as it was (16 levels, so the 20-level sweep
empties it of a level before that level's next run) and as it is (every level kept), side by
side in one process.

    .venv/bin/python benchmarks/prior_columns.py [--rounds 4]

Each (round, level) plays the same run, same seed, once with each cache; the two caches are
kept apart and swapped in for their own runs, and the order of the pair alternates, so drift of
this noisy machine falls on both. Prints per-round totals, the median per-run ratio and the
per-level sums, and checks that both play the same attempts (the cache changes the speed,
never a run).
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections import OrderedDict

from rich.console import Console
from rich.table import Table

import virtualtools.agents.prior as prior_module
from common import level_files
from virtualtools import load_level
from virtualtools.agents import SSUP, SSUPConfig, play, run_seed

OLD_LEVELS = 16  # what the cache held before it kept every level of a sweep


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=4, help="runs per level (the first one warms nothing)")
    args = ap.parse_args()
    levels = {k: load_level(v) for k, v in level_files().items() if k != "FridgeMagnet"}
    cfg = SSUPConfig.fitted()
    new_limit = prior_module._COLUMN_LEVELS
    caches = {"old": OrderedDict(), "new": OrderedDict()}
    limits = {"old": OLD_LEVELS, "new": new_limit}
    # warm the engine worker on every level (no prior columns: one imagined simulation, no policy)
    for lv in levels.values():
        play(SSUP(SSUPConfig(n_init=1, n_sims=1, n_iters=1, use_update=False)), lv, 0, max_attempts=1)
    prior_module._COLUMNS.clear()
    times = {k: [] for k in caches}
    per_level = {k: dict.fromkeys(levels, 0.0) for k in caches}
    rounds = {k: [0.0] * args.rounds for k in caches}
    same = True
    for i in range(args.rounds):
        for j, (name, lv) in enumerate(levels.items()):
            order = ("old", "new") if (i + j) % 2 == 0 else ("new", "old")
            got = {}
            for which in order:
                prior_module._COLUMNS = caches[which]
                prior_module._COLUMN_LEVELS = limits[which]
                t0 = time.perf_counter()
                got[which] = play(SSUP(cfg), lv, run_seed(0, name, i), max_attempts=11)
                dt = time.perf_counter() - t0
                times[which].append(dt)
                per_level[which][name] += dt
                rounds[which][i] += dt
            same &= [(a.tool, a.position, a.success) for a in got["old"]] == [
                (a.tool, a.position, a.success) for a in got["new"]
            ]
    prior_module._COLUMN_LEVELS = new_limit
    console = Console()
    table = Table(title=f"SSUP runs in sweep order, {len(levels)} levels; seconds (one core)")
    for col in ("round", f"cache of {OLD_LEVELS} levels", f"cache of {new_limit} levels", "ratio"):
        table.add_column(col, justify="right")
    for i in range(args.rounds):
        old, new = rounds["old"][i], rounds["new"][i]
        table.add_row(str(i), f"{old:.1f}", f"{new:.1f}", f"{old / new:.2f}")
    console.print(table)
    lv_table = Table(title="per level, all rounds (s)")
    for col in ("level", "old", "new", "ratio"):
        lv_table.add_column(col, justify="right")
    for name in levels:
        o, n = per_level["old"][name], per_level["new"][name]
        lv_table.add_row(name, f"{o:.1f}", f"{n:.1f}", f"{o / n:.2f}")
    console.print(lv_table)
    ratios = [o / n for o, n in zip(times["old"], times["new"])]
    console.print(
        f"median per-run ratio old/new {statistics.median(ratios):.2f}; rounds after the first: "
        f"{sum(rounds['old'][1:]) / max(1e-9, sum(rounds['new'][1:])):.2f}x; "
        f"same attempts in every run: {same}"
    )
    if not same:
        raise SystemExit("the two caches played different runs")


if __name__ == "__main__":
    main()
