"""Replaying recorded human placements through the engine: the fidelity check.

Each distinct placement (level file, tool, x, y) is simulated once, deterministically, as the
original ToolPicker ran it, and compared with the recorded ``SuccessPlace``.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from ..errors import LevelError
from ..world import Level, load_level, simulate_many
from ..world.files import LAUNCH_SWAP, find_level_files
from ..world.versions import engine_info
from .humans import HumanDataError, read_humans

__all__ = ["LAUNCH_SWAP", "ReplayError", "ReplayResult", "read_humans", "replay_humans"]


class ReplayError(HumanDataError):
    """The human data and the level files do not fit together (a trial without a level file)."""


@dataclass
class ReplayResult:
    """One row per human placement: the recorded outcome and the engine's; ``engine`` is the
    :func:`virtualtools.engine_info` of the engine that ran it."""

    rows: pd.DataFrame
    engine: dict[str, str] = field(default_factory=engine_info)

    @property
    def agreement(self) -> int:
        """How many rows the engine reproduces."""
        return int((self.rows["engine_success"] == self.rows["human_success"]).sum())

    @property
    def total(self) -> int:
        """How many rows (placements) were replayed."""
        return len(self.rows)

    def per_level(self) -> pd.DataFrame:
        """Per trial: its file, placements, successes (human, engine), illegal ones, agreement."""
        r = self.rows
        g = r.groupby("trial", sort=True)
        return pd.DataFrame(
            {
                "level_file": g["level_file"].first(),
                "placements": g.size(),
                "human_successes": g["human_success"].sum(),
                "engine_successes": g["engine_success"].sum(),
                "illegal": (~g["legal"].apply(lambda s: s.astype(bool))).groupby(level=0).sum(),
                "agree": g.apply(
                    lambda d: int((d["engine_success"] == d["human_success"]).sum()), include_groups=False
                ),
            }
        )

    def disagreements(self) -> pd.DataFrame:
        """The rows whose engine outcome differs from the recorded one."""
        return self.rows[self.rows["engine_success"] != self.rows["human_success"]]

    def to_json(self) -> str:
        """The replay as JSON: the engine that ran it, the agreement, and every row."""
        return json.dumps(
            {
                "engine": self.engine,
                "agreement": self.agreement,
                "total": self.total,
                "rows": json.loads(self.rows.to_json(orient="records")),
            },
            indent=1,
        )


def replay_humans(
    humans: pd.DataFrame,
    level_dirs: list[str | Path],
    *,
    trial_map: dict[str, str] | None = None,
    executor=None,
    stop_early: bool = True,
    progress: Callable[[int], None] | None = None,
) -> ReplayResult:
    """Simulate every distinct human placement of ``humans`` (a :func:`read_humans` frame) on the
    level files found in ``level_dirs`` (files or folders, searched recursively).

    ``trial_map`` maps trial names to level file stems (e.g. :data:`LAUNCH_SWAP` for the
    published release); ``progress`` is called after each trial with its number of rows.
    """
    try:
        files = find_level_files(level_dirs)
    except LevelError as e:
        raise ReplayError(str(e)) from None
    trial_map = trial_map or {}
    trials = sorted(humans["Trial"].unique())
    stems = {t: trial_map.get(t, t) for t in trials}
    missing = sorted(t for t in trials if stems[t] not in files)
    if missing:
        raise ReplayError(f"no level file for trial(s) {missing} in {[str(d) for d in level_dirs]}")
    rows = []
    for trial in trials:
        level: Level = load_level(files[stems[trial]])
        sub = humans[humans["Trial"] == trial]
        keys = list(dict.fromkeys(zip(sub["Tool"], sub["PosX"].astype(float), sub["PosY"].astype(float))))
        outcomes = simulate_many(level, [(t, (x, y)) for t, x, y in keys], executor=executor, stop_early=stop_early)
        by_key = dict(zip(keys, outcomes))
        for _, h in sub.iterrows():
            o = by_key[(h["Tool"], float(h["PosX"]), float(h["PosY"]))]
            rows.append(
                {
                    "subject": h["ID"],
                    "trial": trial,
                    "level_file": files[stems[trial]].name,
                    "attempt": h.get("AttemptNum"),
                    "tool": h["Tool"],
                    "x": float(h["PosX"]),
                    "y": float(h["PosY"]),
                    "human_success": bool(h["SuccessPlace"]),
                    "legal": o.legal,
                    "reason": o.reason.value if o.reason else None,
                    "engine_success": o.success,
                    "engine_time": o.time,
                    "min_distance": o.min_distance,
                    "stopped_early": o.stopped_early,
                }
            )
        if progress:
            progress(len(sub))
    return ReplayResult(pd.DataFrame(rows))
