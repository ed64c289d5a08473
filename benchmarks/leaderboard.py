"""Render the leaderboard's tables from the score files that ``vtools evaluate/baseline --json``
wrote (docs/leaderboard/<setup>-<row>.json), in the row order below.

    .venv/bin/python benchmarks/leaderboard.py [docs/leaderboard]
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

ROWS = {
    "random": "exact random (guessing with replacement)",
    "guessing": "guessing agent, sampled (5 runs per level and fold)",
    "ranking": "cache ranking (150 candidates)",
    "ssup": "SSUP (default parameters, 1 run per level and fold)",
    "sb3": "Stable-Baselines3 PPO over the 150 cache candidates",
    "people": "people (their counted placements)",
}
MAIN = ("auccess10", "auccess100", "solved10", "attempts", "sims_per_attempt")
HUMAN = ("total_abcs", "attempt_rmse", "accuracy_rmse", "r_attempts", "r_accuracy")
LABELS = {
    "auccess10": "AUCCESS@10",
    "auccess100": "AUCCESS@100",
    "solved10": "solved within 10",
    "attempts": "mean attempts",
    "sims_per_attempt": "simulations / attempt",
    "total_abcs": "total ABCS",
    "attempt_rmse": "attempts RMSE",
    "accuracy_rmse": "accuracy RMSE",
    "r_attempts": "r(attempts)",
    "r_accuracy": "r(accuracy)",
}
SETUPS = ("within_template", "cross_template", "generated_to_people")


def cell(entry: dict | None, digits: int = 3) -> str:
    if entry is None or entry["mean"] is None:
        return "–"
    m, sd = entry["mean"], entry["sd"]
    if sd is None or (isinstance(sd, float) and math.isnan(sd)) or abs(sd) < 0.5 * 10**-digits:
        return f"{m:.{digits}f}"
    return f"{m:.{digits}f} ± {sd:.{digits}f}"


def table(folder: Path, setup: str, columns: tuple[str, ...]) -> list[str]:
    lines = ["| row | " + " | ".join(LABELS[c] for c in columns) + " |", "|---" * (len(columns) + 1) + "|"]
    for key, label in ROWS.items():
        path = folder / f"{setup}-{key}.json"
        if not path.is_file():
            continue
        summary = json.loads(path.read_text())["summary"]
        if columns == HUMAN and "total_abcs" not in summary:
            continue
        lines.append(f"| {label} | " + " | ".join(cell(summary.get(c)) for c in columns) + " |")
    return lines


def main() -> None:
    folder = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parents[1] / "docs" / "leaderboard"
    for setup in SETUPS:
        print(f"### {setup}\n")
        print("\n".join(table(folder, setup, MAIN)))
        if setup == "generated_to_people":
            print("\nHuman fit (against people's counted placements):\n")
            print("\n".join(table(folder, setup, HUMAN)))
        print()


if __name__ == "__main__":
    main()
