"""Simulating placements: ``simulate`` for one, ``is_legal``/``check_placement`` for the rule."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from ..errors import PlacementError
from .bridge import engine
from .level import Level
from .outcome import IllegalReason, Legality, Outcome


def _position(position: Any) -> tuple[float, float]:
    try:
        x, y = (float(v) for v in position)
    except (TypeError, ValueError):
        raise PlacementError(f"a position is two numbers (x, y), got {position!r}") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise PlacementError(f"a position must be finite, got {position!r}")
    return x, y


def _tool(level: Level, tool: str) -> str:
    if tool not in level.tools:
        raise PlacementError(
            f"level {level.name or ''} has no tool {tool!r}; its tools are {list(level.tools)}".replace("  ", " ")
        )
    return tool


def level_key(level: Level) -> tuple[str, dict]:
    return level.engine_payload()


def core_options(max_time: float, stop_early: bool, record_path: bool, final_state: bool = True) -> dict[str, Any]:
    if not (max_time > 0 and math.isfinite(max_time)):
        raise PlacementError(f"max_time must be a positive number of seconds, got {max_time!r}")
    return {
        "maxTime": float(max_time),
        "stopEarly": bool(stop_early),
        "recordPath": bool(record_path),
        "finalState": bool(final_state),
    }


def simulate(
    level: Level,
    tool: str,
    position: Sequence[float],
    *,
    max_time: float = 20.0,
    path: bool = True,
    stop_early: bool = True,
) -> Outcome:
    """Place ``tool`` at ``position`` (world coordinates, y up; the tool's own origin) and run
    the physics until success or ``max_time`` world-seconds.

    ``stop_early`` ends runs whose result is decided (every body at rest, no goal timer
    running) and reports them at the time-out, as the full run would end; it never changes an
    outcome on the published human placements (see docs/engine.md). ``path=False`` skips
    recording the trajectory.
    """
    x, y = _position(position)
    key, d = level_key(level)
    reply = engine().request(
        "simulate",
        level_key=key,
        level_dict=d,
        jobs=[{"tool": _tool(level, tool), "pos": [x, y]}],
        options=core_options(max_time, stop_early, path),
    )
    return Outcome.from_core(reply["results"][0], with_path=path)


LEGALITY_RULES = ("chipmunk7", "exact")


def check_placement(level: Level, tool: str, position: Sequence[float], *, rule: str = "chipmunk7") -> Legality:
    """The placement rule: inside the world, and touching nothing (solids, goal areas, blocks).

    ``rule="chipmunk7"`` (the default) decides "touching" as the authors' pipeline did, with
    Chipmunk 7's shape query (it reproduces every recorded human outcome); ``rule="exact"``
    uses exact geometry (within 1e-6 px). See docs/engine.md.
    """
    if rule not in LEGALITY_RULES:
        raise PlacementError(f"rule must be one of {list(LEGALITY_RULES)}, got {rule!r}")
    x, y = _position(position)
    key, d = level_key(level)
    jobs = [{"tool": _tool(level, tool), "pos": [x, y]}]
    r = engine().request("legal", level_key=key, level_dict=d, jobs=jobs, rule=rule)["results"][0]
    return Legality(r["legal"], IllegalReason(r["reason"]) if r["reason"] else None, r["object"])


def is_legal(level: Level, tool: str, position: Sequence[float]) -> bool:
    return check_placement(level, tool, position).legal


def simulate_no_action(level: Level, *, max_time: float = 20.0, path: bool = False, stop_early: bool = True) -> Outcome:
    """The level run with no tool placed (the reward's baseline)."""
    key, d = level_key(level)
    reply = engine().request(
        "simulate",
        level_key=key,
        level_dict=d,
        jobs=[{"tool": None, "pos": [0, 0]}],
        options=core_options(max_time, stop_early, path),
    )
    return Outcome.from_core(reply["results"][0], with_path=path)


def describe(level: Level, tool: str | None = None, position: Sequence[float] = (0.0, 0.0)) -> list[dict[str, Any]]:
    """The bodies the engine builds (mass, moment, position, shapes in body coordinates), with
    the tool placed when given: for inspecting a level and for testing the construction."""
    x, y = _position(position)
    key, d = level_key(level)
    t = _tool(level, tool) if tool is not None else None
    return engine().request("describe", level_key=key, level_dict=d, tool=t, pos=[x, y])["bodies"]
