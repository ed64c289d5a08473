"""Where a model places its later tools, relative to what it has placed before in the run.

    python results/fit/signature.py NAME=RUNS.csv [NAME=RUNS.csv ...]

For every placement after a run's first it prints the share of each kind below, and the chance
that the next placement stays at the current position after k placements in a row there. It
reads any file with the published model files' columns (Trial, Idx, AttemptNum, Tool, PosX,
PosY), so the published runs and ours compare directly (docs/fitting.md, item 10). Positions
are compared exactly: a continuous prior or policy never draws the same position twice.
"""

from __future__ import annotations

import sys
from collections import Counter

import pandas as pd

KINDS = (
    "new position",
    "untried tool at the previous position",
    "untried tool at an older position",
    "retry: an action tried at the previous position",
    "retry: an action tried at an older position",
    "retry: the action just tried",
)
CHAIN = 5  # chains of CHAIN or more placements at one position are pooled


def signature(runs: pd.DataFrame) -> tuple[Counter, Counter, Counter]:
    """Counts of each kind of later placement, and of staying / all after k in a row."""
    kinds, stay, total = Counter(), Counter(), Counter()
    for _, g in runs.sort_values(["Trial", "Idx", "AttemptNum"]).groupby(["Trial", "Idx"]):
        seen: list[tuple[str, float, float]] = []
        k = 1
        for tool, x, y in g[["Tool", "PosX", "PosY"]].itertuples(index=False):
            if seen:
                prev = seen[-1]
                at_prev = (x, y) == prev[1:]
                if (tool, x, y) == prev:
                    kind = KINDS[5]
                elif (tool, x, y) in seen:
                    kind = KINDS[3] if at_prev else KINDS[4]
                elif at_prev:
                    kind = KINDS[1]
                else:
                    kind = KINDS[2] if any((x, y) == s[1:] for s in seen) else KINDS[0]
                kinds[kind] += 1
                total[min(k, CHAIN)] += 1
                stay[min(k, CHAIN)] += at_prev
                k = k + 1 if at_prev else 1
            seen.append((tool, x, y))
    return kinds, stay, total


def main(args: list[str]) -> None:
    if not args or any("=" not in a for a in args):
        sys.exit(__doc__)
    for arg in args:
        name, path = arg.split("=", 1)
        try:
            runs = pd.read_csv(path)
        except (OSError, pd.errors.ParserError) as e:
            sys.exit(f"{path}: cannot read it as a run file: {e}")
        missing = sorted({"Trial", "Idx", "AttemptNum", "Tool", "PosX", "PosY"} - set(runs.columns))
        if missing:
            sys.exit(f"{path}: not a run file, it lacks the column(s) {missing}")
        kinds, stay, total = signature(runs)
        n = sum(kinds.values())
        if not n:
            sys.exit(f"{path}: no run has a second placement, so there is nothing to classify")
        print(f"{name} ({n} later placements)")
        for kind in KINDS:
            print(f"  {kind:48s} {kinds[kind] / n:.3f}")
        chain = "  ".join(f"{k}{'+' if k == CHAIN else ''}: {stay[k] / total[k]:.2f}" for k in sorted(total))
        print(f"  P(next stays | k in a row at a position)       {chain}")


if __name__ == "__main__":
    main(sys.argv[1:])
