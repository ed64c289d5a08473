"""The evidence for the early-stop rule: every distinct legal human placement run to the end
with a per-step trace, deterministic and under SSUP's noise, and candidate rules scored on it.

    .venv/bin/python benchmarks/stop_rule.py [--noise-seeds 0 1000] [--workers 2]

A rule "stop when no point of any body moved faster than v px/s for h s, with no goal timer
running" changes an outcome exactly when a run that succeeds has such a still spell before its
success. For each v the script prints the longest still spell inside any success (the hold
must exceed it: its ratio to the hold is the margin), and for each (v, h) the outcomes it would
change and the world steps it leaves (a run stopped at step k costs k of the 200 steps).
"""

from __future__ import annotations

import argparse
import statistics
from collections import defaultdict

import numpy as np
from rich.console import Console
from rich.table import Table

from common import human_placements, level_files
from virtualtools import load_level
from virtualtools.world.bridge import engine
from virtualtools.world.executors import ProcessPool

SPEEDS = (1, 2, 5)
HOLDS = (0.3, 0.4, 0.6)
NOISE = {"collision_direction": 0.2, "collision_elasticity": 0.2}


def trace_level(task):
    """(still-speed trace, goal-timer trace, success, steps) for each placement on one level."""
    path, jobs, seed = task
    level = load_level(path)
    key, d = level.engine_payload()
    if seed is not None:
        jobs = [dict(j, noise=NOISE, seed=seed + i) for i, j in enumerate(jobs)]
    out = []
    for i in range(0, len(jobs), 100):
        results = engine().request(
            "simulate",
            level_key=key,
            level_dict=d,
            jobs=jobs[i : i + 100],
            options={"stopEarly": False, "trace": True, "finalState": False},
        )["results"]
        for r in results:
            tr = np.asarray(r["trace"], dtype=float)
            out.append((tr[:, 3], tr[:, 2] > 0, bool(r["success"]), int(r["steps"])))
    return out


def longest_still(point, running, success_step, v):
    """Longest run of world steps before success with every point slower than v and no timer."""
    still = (point[: success_step - 1] < v) & ~running[: success_step - 1]
    best = cur = 0
    for s in still:
        cur = cur + 1 if s else 0
        best = max(best, cur)
    return best


def stop_step(point, running, v, hold_steps, horizon=200):
    cur = 0
    for k, (p, r) in enumerate(zip(point, running)):
        cur = cur + 1 if (p < v and not r) else 0
        if cur >= hold_steps and k + 1 < horizon:
            return k + 1
    return None


def score(runs, title):
    table = Table(title=title)
    for col in ("v (px/s)", "longest still spell in a success", "hold (s)", "changed outcomes", "median steps", "mean"):
        table.add_column(col, justify="right")
    for v in SPEEDS:
        spell = max(longest_still(p, r, n, v) for p, r, ok, n in runs if ok) / 10
        for h in HOLDS:
            hold = round(h * 10)
            steps, changed = [], 0
            for p, r, ok, n in runs:
                k = stop_step(p, r, v, hold)
                if k is not None and k < n:
                    steps.append(k)
                    changed += ok  # a success stopped before it happened
                else:
                    steps.append(n)
            table.add_row(
                str(v),
                f"{spell:.1f} s",
                f"{h:.1f}",
                str(changed),
                f"{statistics.median(steps):.1f}",
                f"{statistics.fmean(steps):.1f}",
            )
    Console().print(table)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--noise-seeds", type=int, nargs="*", default=[0, 1000])
    ap.add_argument("--workers", type=int, default=None)
    args = ap.parse_args()
    files = level_files()
    by_level = defaultdict(list)
    for name, tool, x, y in human_placements(paper_only=False):
        by_level[name].append({"tool": tool, "pos": [x, y]})
    pool = ProcessPool(args.workers)
    for seed in [None, *args.noise_seeds]:
        tasks = [(files[name], jobs, seed) for name, jobs in sorted(by_level.items())]
        runs = [r for level_runs in pool.map(trace_level, tasks) for r in level_runs]
        what = "deterministic" if seed is None else f"noise {NOISE}, seeds from {seed}"
        score(runs, f"{len(runs)} placements, {sum(r[2] for r in runs)} successes, {what}")
    pool.close()


if __name__ == "__main__":
    main()
