"""``vtools check LEVEL.json``: is the level valid, what happens with no action, and how often
does a random placement of each tool solve it (the grid guessing rate, ``levels.grid_rate``)."""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from ..cli_support import in_range, progress
from .grid_rate import OFFSET, STEP, GridRate, grid, grid_rate

if TYPE_CHECKING:
    from ..world import Level, Outcome
    from .review import Finding


@dataclass(frozen=True)
class DesignCheck:
    """What ``vtools check`` finds on a valid level: the review's findings, the grid's guessing
    rates, whether no action solves it and the no-action run."""

    step: int
    findings: list[Finding]
    rates: dict[str, GridRate]
    no_action_solves: bool
    baseline: Outcome

    def record(self) -> dict[str, Any]:
        """The JSON record of ``vtools check --json`` (less the file and the engine)."""
        n = len(grid(self.step, OFFSET))
        return {
            "valid": True,
            "no_action": {
                "success": self.no_action_solves,
                "time": self.baseline.time,
                "min_distance": self.baseline.min_distance,
            },
            "guessing": {
                t: {"rate": r.rate, "successes": r.successes, "legal": r.legal, "grid": n}
                for t, r in self.rates.items()
            },
            "grid": {"step": self.step, "offset": OFFSET},
            "findings": [
                {"severity": f.severity, "code": f.code, "message": f.message, "where": list(f.where)}
                for f in self.findings
            ],
        }


def check_design(
    level: Level, *, step: int = STEP, executor: Any = None, advance: Callable[[int], None] | None = None
) -> DesignCheck:
    """Review ``level`` as ``vtools check`` does: the no-action run, each tool's rate on the
    ``step``-px grid and the design review; ``advance(n)`` counts grid points as they are done
    (``len(grid) * tools`` in all)."""
    from ..world import simulate_no_action  # noqa: PLC0415
    from .batch import no_action_succeeds  # noqa: PLC0415
    from .review import review  # noqa: PLC0415

    # no_action_succeeds: a level whose target is the placed tool cannot be solved by nothing.
    solved = no_action_succeeds(level)
    baseline = simulate_no_action(level)
    points = grid(step, OFFSET)
    rates = {}
    for tool in level.tool_order:
        r = grid_rate(level, tool, step=step, offset=OFFSET, executor=executor, progress=advance)
        if advance:
            advance(len(points) - r.legal)
        rates[tool] = r
    findings = review(level, rates=rates, no_action_solves=solved, grid_step=step)
    return DesignCheck(step, findings, rates, solved, baseline)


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
    from ..world import load_level  # noqa: PLC0415
    from ..world.versions import engine_info  # noqa: PLC0415

    level = load_level(level_file)  # every validation error ends the command here
    points = grid(step, OFFSET)
    with progress("guessing grid", len(points) * len(level.tool_order)) as advance:
        result = check_design(level, step=step, executor=workers if workers > 1 else None, advance=advance)
    findings, rates, solved, baseline = result.findings, result.rates, result.no_action_solves, result.baseline
    failed = any(f.severity == "error" or strict for f in findings)
    if as_json:
        record = {"level": level.name, "file": str(level_file), **result.record(), "engine": engine_info()}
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
