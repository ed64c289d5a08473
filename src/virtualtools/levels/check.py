"""``vtools check LEVEL.json``: is the level valid, what happens with no action, and how often
does a random placement of each tool solve it (the grid guessing rate, ``levels.guessing``)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from ..cli_support import in_range, progress
from .guessing import OFFSET, STEP, grid, grid_rate


def check(
    level_file: Annotated[Path, typer.Argument(help="a level JSON file")],
    step: Annotated[
        int,
        typer.Option(callback=in_range(5, 300), help=f"guessing grid spacing in px ({STEP}: the bundled levels' grid)"),
    ] = STEP,
    workers: Annotated[
        int, typer.Option(callback=in_range(1), help="processes for the guessing grid (1 = this process)")
    ] = 1,
    as_json: Annotated[bool, typer.Option("--json", help="print the result as JSON")] = False,
    strict: Annotated[bool, typer.Option("--strict", help="exit 1 on a warning too, not only on an error")] = False,
) -> None:
    """Validate a level and review its design (errors: what cannot be played; warnings: what is
    almost surely a mistake), then print its no-action outcome and each tool's guessing rate: the
    share of legal grid placements (every STEP px, deterministic physics) that solve it. Exits 1
    on an error, and with --strict on a warning."""
    from .. import engine_info  # noqa: PLC0415
    from ..world import load_level, simulate_no_action  # noqa: PLC0415
    from .batch import no_action_succeeds  # noqa: PLC0415
    from .review import review  # noqa: PLC0415

    level = load_level(level_file)  # every validation error ends the command here
    # no_action_succeeds: a level whose target is the placed tool cannot be solved by nothing.
    solved = no_action_succeeds(level)
    baseline = simulate_no_action(level)
    points = grid(step, OFFSET)
    rates = {}
    with progress("guessing grid", len(points) * len(level.tool_order)) as advance:
        for tool in level.tool_order:
            r = grid_rate(
                level, tool, step=step, offset=OFFSET, executor=workers if workers > 1 else None, progress=advance
            )
            advance(len(points) - r.legal)
            rates[tool] = r
    findings = review(level, rates=rates, no_action_solves=solved, grid_step=step)
    failed = any(f.severity == "error" or strict for f in findings)
    if as_json:
        record = {
            "level": level.name,
            "file": str(level_file),
            "valid": True,
            "no_action": {"success": solved, "time": baseline.time, "min_distance": baseline.min_distance},
            "guessing": {
                t: {"rate": r.rate, "successes": r.successes, "legal": r.legal, "grid": len(points)}
                for t, r in rates.items()
            },
            "grid": {"step": step, "offset": OFFSET},
            "findings": [
                {"severity": f.severity, "code": f.code, "message": f.message, "where": list(f.where)} for f in findings
            ],
            "engine": engine_info(),
        }
        typer.echo(json.dumps(record))
        if failed:
            raise typer.Exit(1)
        return
    n_err = sum(f.severity == "error" for f in findings)
    verdict = "valid" if not n_err else f"builds, but cannot be played ({n_err} error{'s' * (n_err > 1)})"
    typer.echo(
        f"{level_file}: {verdict} ({len(level.objects)} objects, goal {level.gcond.type if level.gcond else 'none'})"
    )
    for f in findings:
        typer.echo(f"  {f}")
    if solved:
        typer.echo(f"no action: SOLVES the level at t = {baseline.time:.1f} s (a level should need a tool)")
    else:
        typer.echo(f"no action: fails (min distance to the goal {baseline.min_distance:.1f} px)")
    typer.echo(f"guessing rate on a {step}-px grid ({len(points)} points, illegal ones left out):")
    for tool, r in rates.items():
        typer.echo(f"  {tool}: {r.rate:.3f} ({r.successes}/{r.legal} legal placements solve it)")
    if failed:
        raise typer.Exit(1)
