"""What a simulation returns: typed results, never tuples whose shape depends on a flag."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum

import numpy as np

SAMPLE_DT = 0.1  # world seconds between path samples (the original's basic timestep)


class IllegalReason(str, Enum):
    """Why a placement was refused (ORIGINAL-SEMANTICS §4.3)."""

    OUTSIDE = "outside"  # the position is not strictly inside (0, 600) on both axes
    OVERLAP = "overlap"  # the tool touches or overlaps a solid object
    GOAL = "goal"  # the tool touches or overlaps a goal area or a container's interior
    BLOCK = "block"  # the tool touches or overlaps a grey no-placement region


@dataclass(frozen=True)
class Legality:
    legal: bool
    reason: IllegalReason | None = None
    blocker: str | None = None  # the object or block in the way

    def __bool__(self) -> bool:
        return self.legal

    def describe(self) -> str:
        if self.legal:
            return "legal"
        if self.reason is IllegalReason.OUTSIDE:
            return "illegal: the position is outside the world"
        what = {
            IllegalReason.OVERLAP: "the object",
            IllegalReason.GOAL: "the goal area of",
            IllegalReason.BLOCK: "the block",
        }
        return f"illegal: the tool touches or overlaps {what[self.reason]} {self.blocker!r}"


@dataclass(frozen=True)
class Path:
    """Body positions and angles of every dynamic object, sampled every 0.1 world-seconds
    from the initial state (sample 0) on. ``states[name]`` has shape (n_samples, 3): x, y, angle."""

    states: dict[str, np.ndarray]
    dt: float = SAMPLE_DT

    @property
    def times(self) -> np.ndarray:
        n = len(next(iter(self.states.values()))) if self.states else 0
        return np.arange(n) * self.dt

    def __repr__(self) -> str:
        n = len(self.times)
        return f"Path({n} samples of {', '.join(self.states)})"

    def positions(self, name: str) -> np.ndarray:
        return self.states[name][:, :2]

    def angles(self, name: str) -> np.ndarray:
        return self.states[name][:, 2]


@dataclass(frozen=True)
class Outcome:
    """The result of one placement.

    ``time`` is the world time at which the run ended: the success time on the 0.1 s grid, or
    the time-out (20.000000000000014 for the default 20 s, as the original reports it).
    ``min_distance`` is the minimum distance of the target(s) to the goal over the path samples,
    the ingredient of the paper's reward. An illegal placement is never simulated: ``legal`` is
    False, ``reason`` says why, and ``time``/``min_distance`` are None.
    """

    legal: bool
    success: bool
    time: float | None = None
    min_distance: float | None = None
    path: Path | None = None
    reason: IllegalReason | None = None
    blocker: str | None = None
    final_state: dict[str, tuple[float, float, float]] | None = field(default=None, repr=False)
    stopped_early: bool = False
    steps: int = 0

    @classmethod
    def from_core(cls, r: dict, with_path: bool) -> Outcome:
        if not r["legal"]:
            return cls(legal=False, success=False, reason=IllegalReason(r["reason"]), blocker=r.get("blocker"))
        path = None
        if with_path and "path" in r:
            p = r["path"]
            path = Path({n: np.asarray(f, dtype=float) for n, f in zip(p["names"], p["frames"])})
        return cls(
            legal=True,
            success=bool(r["success"]),
            time=r["time"],
            # No target to measure (nothing placed on a level whose target is the tool): inf.
            min_distance=math.inf if r["min_distance"] is None else r["min_distance"],
            path=path,
            final_state={n: (x, y, a) for n, x, y, a in r["final"]} if "final" in r else None,
            stopped_early=bool(r["stopped_early"]),
            steps=int(r["steps"]),
        )
