"""The main job in miniature: SSUP plays a level a few times, its attempts beside people's where
there are people's, and a picture of its placements and of a solving trajectory.

``vtools demo`` (and ``make demo``) runs it on a bundled level.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..agents import SSUP, Attempt, SSUPConfig, play, run_seed
from ..analysis.outcomes import SampleOutcomes
from ..world import Level, simulate


@dataclass(frozen=True)
class DemoResult:
    """What the demo played: each run's attempts, and the picture it drew."""

    level: Level
    trial: str
    runs: list[list[Attempt]]
    picture: Path

    @property
    def solved(self) -> list[bool]:
        return [bool(r) and r[-1].success for r in self.runs]

    @property
    def total_attempts(self) -> list[int]:
        """Attempts to the solution, 11 for an unsolved run (the published files' convention)."""
        return [len(r) if ok else 11 for r, ok in zip(self.runs, self.solved)]


def run_demo(
    level: Level,
    trial: str,
    *,
    runs: int,
    seed: int,
    out: Path,
    config: SSUPConfig | None = None,
    on_run: Callable[[], None] | None = None,
) -> DemoResult:
    """Play SSUP ``runs`` times on ``level`` (run i seeded from ``seed``, ``trial``, i, as the
    runner seeds it) and draw ``out`` (PNG); ``on_run`` is called after each run."""
    agent = SSUP(config)
    played = []
    for i in range(runs):
        played.append(play(agent, level, run_seed(seed, trial, i)))
        if on_run:
            on_run()
    result = DemoResult(level, trial, played, out)
    draw_demo(result, out)
    return result


def draw_demo(result: DemoResult, out: Path) -> Path:
    """Left: every placement of every run (tool colour; a star for a solving one). Right: the
    first solving placement with the trajectory of every moving body."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from ..render.motion import draw_paths
    from ..render.scene import draw_level, tool_color

    level = result.level
    fig = Figure(figsize=(10, 5.3), dpi=100)
    FigureCanvasAgg(fig)
    left, right = fig.subplots(1, 2)
    draw_level(left, level)
    order = list(level.tool_order)
    for run in result.runs:
        for a in run:
            marker, size = ("*", 140) if a.success else ("o", 28)
            left.scatter(*a.position, marker=marker, s=size, c=tool_color(a.tool, order), edgecolors="k", zorder=8)
    n_solved = sum(result.solved)
    left.set_title(f"{result.trial}: SSUP's placements, {len(result.runs)} runs ({n_solved} solved)", fontsize=10)
    handles = [left.scatter([], [], c=tool_color(t, order), edgecolors="k", s=28, label=t) for t in order]
    left.legend(handles=handles, loc="upper right", fontsize=8, framealpha=0.8)
    solving = next((r[-1] for r, ok in zip(result.runs, result.solved) if ok), None)
    if solving is None:
        draw_level(right, level)
        right.set_title("no run solved the level", fontsize=10)
    else:
        outcome = simulate(level, solving.tool, solving.position, path=True)
        draw_level(right, level, placement=(solving.tool, solving.position))
        draw_paths(right, outcome, tool_color(solving.tool, order), lw=1.4)
        x, y = solving.position
        right.set_title(
            f"a solution: {solving.tool} at ({x:.0f}, {y:.0f}), solved at {outcome.time:.1f} s", fontsize=10
        )
    for ax in (left, right):
        ax.set_xticks([])
        ax.set_yticks([])
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, format="png")
    return out


def outcomes(total_attempts: list[int]) -> SampleOutcomes:
    """The runs as the analysis package counts them (accuracy, mean attempts; PAPER-METRICS)."""
    return SampleOutcomes.from_runs(np.asarray(total_attempts))
