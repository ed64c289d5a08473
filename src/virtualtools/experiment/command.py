"""The main job, `vtools demo`: the bundled level suite, simulated."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from ..world import load_level, simulate

SUITE = Path(__file__).resolve().parents[1] / "levels" / "suite"
console = Console()


def demo(
    levels: Annotated[Path, typer.Option(help="Folder of levels with certified placements in their meta")] = SUITE,
) -> None:
    """Simulate each bundled level's certified solutions and failures and print the outcomes."""
    files = sorted(levels.glob("*.json"))
    if not files:
        console.print(f"[red]error:[/red] no levels in {levels}")
        raise typer.Exit(2)
    table = Table(title=f"{len(files)} bundled levels: certified solutions and failures, simulated")
    for col in ("level", "concept", "placement", "expected", "outcome", "time (s)", "min dist (px)"):
        table.add_column(col)
    agree = total = 0
    for f in files:
        level = load_level(f)
        meta = level.extra.get("meta", {})
        cases = [(p, True) for p in meta.get("solutions", [])[:1]] + [(p, False) for p in meta.get("failures", [])[:1]]
        for i, (p, want) in enumerate(cases):
            out = simulate(level, p["tool"], p["position"], path=False)
            total += 1
            agree += out.success == want
            verdict = "[green]success[/green]" if out.success else "[red]failure[/red]"
            table.add_row(
                level.name if i == 0 else "",
                meta.get("concept", "")[:48] if i == 0 else "",
                f"{p['tool']} at ({p['position'][0]:g}, {p['position'][1]:g})",
                "solve" if want else "fail",
                verdict,
                f"{out.time:.1f}",
                f"{out.min_distance:.1f}",
            )
    console.print(table)
    console.print(f"{agree}/{total} placements behave as certified")
    if agree != total:
        raise typer.Exit(1)


def register(app: typer.Typer) -> None:
    app.command("demo")(demo)
