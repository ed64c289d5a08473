"""Per level: median ms per simulated placement, with the fast paths and with only the original's
stop (at success or 20 s), against a bare loop of stock chipmunk-js (no patches) stepping the same
scene for 2,200 steps.

    .venv/bin/python benchmarks/engine.py [--per-level 12]

Every figure is measured in this one run, side by side, through the Python API (so the bridge
is included in all three). The machine is noisy: medians are quoted.
"""

from __future__ import annotations

import argparse
import statistics

from rich.console import Console
from rich.table import Table

from common import bare_chipmunk, human_placements, load, median_ms, timed
from virtualtools import simulate


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--per-level", type=int, default=12)
    args = ap.parse_args()
    placements = human_placements(per_level=args.per_level, paper_only=False)
    levels = sorted({p[0] for p in placements})
    table = Table(title=f"ms per placement (median of {args.per_level} human placements per level)")
    for col in ("level", "fast paths", "original stop", "bare chipmunk-js", "fast / bare", "orig. stop / bare"):
        table.add_column(col, justify="right" if col != "level" else "left")
    all_fast, all_full, all_bare, ratios = [], [], [], []
    for name in levels:
        level = load(name)
        mine = [p for p in placements if p[0] == name]
        simulate(level, mine[0][1], mine[0][2:], path=False)  # warm the worker and the level cache
        fast, full, bare = [], [], []
        for _, tool, x, y in mine:
            fast.append(timed(simulate, level, tool, (x, y), path=False))
            full.append(timed(simulate, level, tool, (x, y), path=False, stop_early=False))
            bare.append(timed(bare_chipmunk, level, tool, (x, y)))
        f, u, b = median_ms(fast), median_ms(full), median_ms(bare)
        all_fast += fast
        all_full += full
        all_bare += bare
        ratios.append(f / b)
        table.add_row(name, f"{f:.1f}", f"{u:.1f}", f"{b:.1f}", f"{f / b:.2f}", f"{u / b:.2f}")
    f, u, b = median_ms(all_fast), median_ms(all_full), median_ms(all_bare)
    table.add_row("[bold]all placements", f"{f:.1f}", f"{u:.1f}", f"{b:.1f}", f"{f / b:.2f}", f"{u / b:.2f}")
    Console().print(table)
    print(f"median over levels of fast/bare: {statistics.median(ratios):.2f}")


if __name__ == "__main__":
    main()
