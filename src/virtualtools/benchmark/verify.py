"""Verified scoring: every counted placement of an attempt log is played again with the engine,
and the log is scored only if the engine agrees with every outcome it claims.

A log says for each placement whether it was illegal, a failure or a success. PHYRE's evaluator
does not take an agent's word for that, and neither does ``vtools evaluate``: the placements of
each run up to and including its first claimed success (the rows the score counts) are
simulated with deterministic physics on the setup's level, identified by the manifest's content
hash, and the engine's legality and success are compared with the claim. A run whose claim the
engine does not give is a :class:`Mismatch`; a log with any is refused
(:class:`VerificationError`, naming how many and the first few) unless the caller trusts it.

Cost: one simulation per counted placement (an illegal one is only checked). Outcomes are kept
per level content hash and engine under ``cache_dir()/verified``, so a log is simulated once;
``cache=False`` simulates everything again and keeps nothing.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from .errors import LogError
from .setups import Setups

EXAMPLES = 5  # mismatches named in a refusal


class VerificationError(LogError):
    """The engine does not give the outcomes an attempt log claims."""


@dataclass(frozen=True)
class Mismatch:
    """One placement whose claimed outcome the engine does not give."""

    line: int  # the CSV line (the header is line 1)
    fold: int
    level: str
    run: int
    tool: str
    position: tuple[float, float]
    claimed: str
    engine: str

    def __str__(self) -> str:
        x, y = self.position
        return (f"line {self.line}: fold {self.fold}, {self.level}, run {self.run}: {self.tool} at ({x:g}, {y:g}) "
                f"claimed {self.claimed}, the engine gives {self.engine}")  # fmt: skip


@dataclass
class Verification:
    """What verifying a log did: placements checked, simulated afresh, and every mismatch."""

    placements: int = 0
    simulated: int = 0
    seconds: float = 0.0
    mismatches: list[Mismatch] = field(default_factory=list)

    def summary(self) -> str:
        """One line for the terminal."""
        return (f"verified {self.placements} placement(s) with the engine ({self.simulated} simulated now, "
                f"{self.placements - self.simulated} from the cache) in {self.seconds:.1f} s: "
                f"{len(self.mismatches)} mismatch(es)")  # fmt: skip


_NAMES = {1: "success", 0: "failure", -1: "illegal"}


def counted(df: pd.DataFrame) -> pd.DataFrame:
    """The rows of a read log (``scoring.read_log``) that a score counts: each run's rows, in
    file order, up to and including its first success (illegal rows among them too)."""
    first = df[df["outcome"] == 1].reset_index().groupby(["fold", "level", "run"])["index"].min()
    stop = df.set_index(["fold", "level", "run"]).index.map(first).to_numpy(float)
    return df[~(df.index.to_numpy() > stop)]  # NaN (never solved): keep every row


def verify(
    df: pd.DataFrame,
    setups: Setups,
    *,
    people_levels: str | Path | None = None,
    executor: Any = None,
    cache: bool = True,
    path: str | Path = "log",
    progress: Any = None,
) -> Verification:
    """Play the counted rows of the read log ``df`` with the engine; the mismatches found."""
    from ..world.simulate import simulate_many

    t0 = time.perf_counter()
    rows = counted(df)
    report = Verification(placements=len(rows))
    for name, g in rows.groupby("level", sort=False):
        level = setups.level(str(name), people_levels)
        unknown = sorted(set(g["tool"]) - set(level.tool_order))
        if unknown:
            i = g.index[g["tool"].isin(unknown)][0]
            raise LogError(f"{path}: line {int(i) + 2}: tool {unknown[0]!r} is not a tool of level {name!r} "
                           f"(its tools are {list(level.tool_order)})")  # fmt: skip
        known = _Outcomes(level, cache)
        keys = [(t, float(x), float(y)) for t, x, y in zip(g["tool"], g["x"], g["y"], strict=True)]
        todo = sorted({k for k in keys if k not in known and math.isfinite(k[1]) and math.isfinite(k[2])})
        if todo:
            outs = simulate_many(level, [(t, (x, y)) for t, x, y in todo], executor=executor)
            for k, o in zip(todo, outs, strict=True):
                known[k] = 1 if o.success else 0 if o.legal else -1
            report.simulated += len(todo)
            known.save()
        for i, k, claimed in zip(g.index, keys, g["outcome"], strict=True):
            engine = known.get(k, -1)  # a position that is not finite is outside the world
            if engine != claimed:
                r = rows.loc[i]
                report.mismatches.append(Mismatch(int(i) + 2, int(r["fold"]), str(name), int(r["run"]), k[0],
                                                  (k[1], k[2]), _NAMES[int(claimed)], _NAMES[engine]))  # fmt: skip
        if progress:
            progress(str(name))
    report.mismatches.sort(key=lambda m: m.line)
    report.seconds = time.perf_counter() - t0
    return report


def refusal(path: str | Path, report: Verification) -> VerificationError:
    """The error that refuses a log with mismatches: how many, and the first few."""
    m = report.mismatches
    runs = len({(x.fold, x.level, x.run) for x in m})
    lines = "\n".join(f"  {x}" for x in m[:EXAMPLES])
    more = f"\n  ... and {len(m) - EXAMPLES} more" if len(m) > EXAMPLES else ""
    return VerificationError(
        f"{path}: the engine does not give {len(m)} of the {report.placements} counted placement(s) "
        f"({runs} run(s)) the outcome the log claims:\n{lines}{more}\n"
        "Score what the engine gives by logging its outcomes, or pass --trust-outcomes to score the claims "
        "(the score is then marked unverified)."
    )


class _Outcomes(dict):
    """(tool, x, y) -> engine outcome (1 success, 0 failure, -1 illegal) on one level, read from
    and written to the verification cache unless ``cache`` is False."""

    def __init__(self, level: Any, cache: bool):
        super().__init__()
        self.path: Path | None = None
        if not cache:
            return
        from .baselines import _key

        key = _key(level, "verified")
        self.path = key.with_name(key.name + ".json")
        try:
            for k, v in json.loads(self.path.read_text()).items():
                tool, x, y = k.rsplit("|", 2)
                self[(tool, float(x), float(y))] = int(v)
        except (OSError, ValueError):
            pass

    def save(self) -> None:
        if self.path is None:
            return
        from .baselines import _store

        _store(self.path, json.dumps({f"{t}|{x!r}|{y!r}": v for (t, x, y), v in self.items()}))
