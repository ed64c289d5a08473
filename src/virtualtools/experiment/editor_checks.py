"""The level editor's server-side checks, built here because they come from the layers above
``web/``: ``vtools check`` (``levels/``: review, no-action run, guessing grid and its points
for the heat map) and SSUP's solvability (``agents/``: a few runs of the fitted model)."""

from __future__ import annotations

from typing import Any

from ..agents import SSUP, SSUPConfig, play, run_seed
from ..errors import VirtualToolsError
from ..levels.batch import legal_mask
from ..levels.check import check_design
from ..levels.grid_rate import OFFSET, grid
from ..web.editor import EditorChecks
from ..web.editor_jobs import Progress
from ..world import Level
from .runner import check_playable

ILLEGAL, FAILS, SOLVES = 0, 1, 2  # a heat-map cell


def review_level(level: Level, params: dict[str, Any], progress: Progress) -> dict[str, Any]:
    """``vtools check`` on ``level`` (grid spacing ``params["step"]``): its record, plus the
    grid itself and, per tool, each point's verdict (0 illegal, 1 fails, 2 solves)."""
    step = int(params["step"])
    points = grid(step, OFFSET)
    progress.add_total(len(points) * len(level.tool_order), "guessing grid")
    result = check_design(level, step=step, advance=progress.advance)
    heat = {}
    for tool, rate in result.rates.items():
        hits = set(rate.hits)
        legal = legal_mask(level, [(tool, p) for p in points])
        heat[tool] = [SOLVES if p in hits else FAILS if ok else ILLEGAL for p, ok in zip(points, legal, strict=True)]
    return {**result.record(), "points": [list(p) for p in points], "heat": heat}


def ssup_solvability(level: Level, params: dict[str, Any], progress: Progress) -> dict[str, Any]:
    """``params["runs"]`` runs of SSUP (the configuration fitted to people) on ``level``: how
    many solve it, in how many attempts, and each run's solving placement."""
    try:
        check_playable("ssup", level.name or "edited", level)  # what `vtools run` refuses
    except VirtualToolsError as e:
        return {"runs": [], "solved": 0, "refused": str(e)}
    runs = int(params["runs"])
    progress.add_total(runs, "SSUP runs")
    agent = SSUP(SSUPConfig.fitted())
    out = []
    for i in range(runs):
        seed = run_seed(0, level.name or "edited", i)
        attempts = play(agent, level, seed)
        last = attempts[-1] if attempts else None
        solved = bool(last and last.success)
        out.append(
            {
                "seed": seed,
                "solved": solved,
                "attempts": len(attempts),
                "placement": {"tool": last.tool, "position": list(last.position)} if solved else None,
            }
        )
        progress.advance(1)
    return {"runs": out, "solved": sum(r["solved"] for r in out), "refused": None}


def editor_checks() -> EditorChecks:
    """Both checks, for :func:`virtualtools.web.editor.create_editor_app`."""
    return EditorChecks(review=review_level, solvability=ssup_solvability)
