"""Writing an attempt log from an agent's placements, e.g. from the ``info`` of
:class:`virtualtools.envs.ToolsAttemptsEnv` steps, in the format ``vtools evaluate`` reads."""

from __future__ import annotations

import csv
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from .scoring import COLUMNS


class AttemptLog:
    """Rows of an attempt log for one setup, written to ``path`` by :meth:`save` (or on ``with``
    exit). Attempts are numbered per (fold, level, run) as the legal placements come."""

    def __init__(self, path: str | Path, setup: str):
        self.path = Path(path)
        self.setup = setup
        self.rows: list[tuple] = []
        self._count: dict[tuple[int, str, int], int] = {}

    def add(
        self,
        fold: int,
        level: str,
        tool: str,
        position: tuple[float, float],
        outcome: str | bool,
        *,
        simulations: int = 0,
        run: int = 0,
    ) -> None:
        """One placement; ``outcome`` is ``"success"``, ``"failure"``, ``"illegal"`` or a bool."""
        if isinstance(outcome, bool):
            outcome = "success" if outcome else "failure"
        key = (int(fold), str(level), int(run))
        attempt = 0
        if outcome != "illegal":
            attempt = self._count[key] = self._count.get(key, 0) + 1
        x, y = position
        self.rows.append((self.setup, key[0], key[1], attempt, tool, float(x), float(y), outcome, simulations, key[2]))

    def add_step(self, fold: int, level: str, info: Mapping[str, Any], *, simulations: int = 0, run: int = 0) -> None:
        """One step of a virtualtools environment, from its ``info`` (legal, tool, position, success)."""
        outcome = "illegal" if not info["legal"] else bool(info["success"])
        self.add(fold, level, info["tool"], info["position"], outcome, simulations=simulations, run=run)

    def save(self) -> Path:
        with open(self.path, "w", newline="") as f:
            w = csv.writer(f, lineterminator="\n")
            w.writerow([*COLUMNS, "run"])
            w.writerows(self.rows)
        return self.path

    def __enter__(self) -> AttemptLog:
        return self

    def __exit__(self, *exc: object) -> None:
        if exc[0] is None:
            self.save()
