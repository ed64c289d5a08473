"""Replaying recorded human placements through the engine: the fidelity check.

Each distinct placement (level file, tool, x, y) is simulated once, deterministically, as the
original ToolPicker ran it, and compared with the recorded ``SuccessPlace``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from ..errors import LevelError, VirtualToolsError
from .level import Level, load_level
from .simulate import simulate_many

HUMAN_COLUMNS = ("ID", "Trial", "Tool", "PosX", "PosY", "SuccessPlace")

# The original release's Launch_A.json and Launch_B.json are swapped relative to its data
# (ENGINE-FIDELITY §3.2): rows labelled Launch_A were played on Launch_B.json, and vice versa.
ORIGINAL_RELEASE_MAP = {"Launch_A": "Launch_B", "Launch_B": "Launch_A"}


class ReplayError(VirtualToolsError, ValueError):
    """The human file or the level folders do not fit together."""


@dataclass
class ReplayResult:
    """One row per human placement: the recorded outcome and the engine's."""

    rows: pd.DataFrame

    @property
    def agreement(self) -> int:
        return int((self.rows["engine_success"] == self.rows["human_success"]).sum())

    @property
    def total(self) -> int:
        return len(self.rows)

    def per_level(self) -> pd.DataFrame:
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
        return self.rows[self.rows["engine_success"] != self.rows["human_success"]]


def read_humans(path: str | Path) -> pd.DataFrame:
    p = Path(path)
    try:
        df = pd.read_csv(p)
    except (OSError, pd.errors.ParserError) as e:
        raise ReplayError(f"{p}: cannot read the human data: {e}") from None
    missing = [c for c in HUMAN_COLUMNS if c not in df.columns]
    if missing:
        raise ReplayError(f"{p}: missing column(s) {missing}; expected at least {list(HUMAN_COLUMNS)}")
    df["SuccessPlace"] = df["SuccessPlace"].map(lambda v: str(v).strip().lower() == "true")
    return df


def find_levels(dirs: list[str | Path]) -> dict[str, Path]:
    """Level files by stem, searched in ``dirs`` in order (the first one wins)."""
    found: dict[str, Path] = {}
    for d in dirs:
        d = Path(d)
        if not d.is_dir():
            raise ReplayError(f"{d}: not a folder of level files")
        for f in sorted(d.glob("*.json")):
            found.setdefault(f.stem, f)
    return found


def replay_humans(
    humans: pd.DataFrame,
    level_dirs: list[str | Path],
    *,
    trial_map: dict[str, str] | None = None,
    executor=None,
    stop_early: bool = True,
    progress: Callable[[int], None] | None = None,
) -> ReplayResult:
    """Simulate every distinct human placement; ``trial_map`` maps trial names to level stems."""
    files = find_levels(level_dirs)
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
        try:
            outcomes = simulate_many(level, [(t, (x, y)) for t, x, y in keys], executor=executor, stop_early=stop_early)
        except LevelError:
            raise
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
