"""World commands: ``vtools simulate`` and ``vtools levels``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from ..cli_support import CliError, in_range, parse_xy, progress
from ..errors import VirtualToolsError
from .files import find_level_files
from .level import load_level
from .objects import Container, Goal
from .outcome import SAMPLE_DT
from .simulate import simulate

console = Console()

# What each column of `vtools levels` means (printed under the table and in --help).
LEVEL_COLUMNS = {
    "level": "the file's name (its stem)",
    "objects": "number of objects in the world (walls included)",
    "dynamic": "how many of them move (density > 0)",
    "blocks": "no-placement regions (grey): tools may not be placed over them",
    "goal condition": "the goal's type and how long it must hold (world seconds)",
    "goal": "the goal object, its type, and 'moving' if the goal itself is dynamic",
    "target": "the object(s) that must reach the goal (PLACED: the placed tool)",
    "tools": "each tool's name and vertex count per convex piece (4+3: two pieces)",
}


def simulate_cmd(
    level_file: Annotated[Path, typer.Argument(help="A level in the original JSON format")],
    tool: Annotated[str, typer.Option("--tool", help="Tool name, e.g. obj1")],
    at: Annotated[str, typer.Option("--at", help="Placement X,Y in world coordinates (y up)")],
    max_time: Annotated[float, typer.Option(callback=in_range(0.1), help="World seconds to simulate")] = 20.0,
    as_json: Annotated[bool, typer.Option("--json", help="Print the outcome as JSON")] = False,
    full: Annotated[bool, typer.Option(help="Run the full horizon, no early stop")] = False,
) -> None:
    """Simulate one placement and print the outcome."""
    pos = parse_xy(at)
    level = load_level(level_file)
    out = simulate(level, tool, pos, max_time=max_time, path=False, stop_early=not full)
    record = {
        "level": level.name,
        "tool": tool,
        "position": list(pos),
        "legal": out.legal,
        "reason": out.reason.value if out.reason else None,
        "blocker": out.blocker,
        "success": out.success,
        "time": out.time,
        "min_distance": out.min_distance,
        "stopped_early": out.stopped_early,
    }
    if as_json:
        from .versions import engine_info  # noqa: PLC0415

        print(json.dumps({**record, "engine": engine_info()}))
        return
    if not out.legal:
        console.print(f"{level.name} {tool} at {at}: [yellow]illegal[/yellow] ({out.reason.value}: {out.blocker})")
        return
    if out.success:
        when = f"[green]success[/green] at t = {out.time:.1f} s"
    elif out.stopped_early:  # reported at the time-out, as the original does; say when it stopped
        when = (
            f"[red]failure[/red]: everything at rest at t = {out.steps * SAMPLE_DT:.1f} s, so the run stopped "
            f"(reported at the {max_time:g} s time-out; --full runs on)"
        )
    else:
        when = f"[red]failure[/red] at the {max_time:g} s time-out"
    console.print(f"{level.name} {tool} at {at}: {when}, min distance {out.min_distance:.2f} px")


def levels_cmd(
    paths: Annotated[list[Path], typer.Argument(help="Level files or folders of level files (searched recursively)")],
) -> None:
    """List levels: objects, goal and tools, one row per level file (columns explained below)."""
    files = sorted(find_level_files(paths).values(), key=lambda f: (str(f.parent), f.stem))
    if not files:
        raise CliError(f"no .json level files in {', '.join(str(p) for p in paths)}")
    table = Table(title=", ".join(str(p) for p in paths))
    for col in LEVEL_COLUMNS:
        table.add_column(col)
    with progress("reading levels", len(files)) as advance:
        for f in files:
            table.add_row(*_level_row(f))
            advance(1)
    console.print(table)
    console.print("Columns:")
    for col, text in LEVEL_COLUMNS.items():
        console.print(f"  [bold]{col}[/bold]: {text}")


def _level_row(f: Path) -> list[str]:
    try:
        lv = load_level(f)
    except VirtualToolsError as e:  # a broken file is a row of the listing, not the end of it
        return [f.stem, f"[red]{e}[/red]", *[""] * (len(LEVEL_COLUMNS) - 2)]
    g = lv.gcond
    goal_kind = ""
    if g and g.goal in lv.objects:
        o = lv.objects[g.goal]
        moving = isinstance(o, Container | Goal) and o.is_dynamic(lv.default_density)
        goal_kind = f"{g.goal} ({o.TYPE}{', moving' if moving else ''})"
    target = ", ".join(g.targets) if g else ""
    tools = "; ".join(f"{n}:{'+'.join(str(len(p)) for p in lv.tools[n])}" for n in lv.tool_order)
    return [
        f.stem,
        str(len(lv.objects)),
        str(len(lv.dynamic_objects())),
        str(len(lv.blocks)),
        f"{g.type} ({g.duration:g} s)" if g else "none",
        goal_kind,
        target,
        tools,
    ]


def register(app: typer.Typer) -> None:
    app.command("simulate")(simulate_cmd)
    app.command("levels", epilog="Columns: " + "; ".join(f"{c}: {t}" for c, t in LEVEL_COLUMNS.items()) + ".")(
        levels_cmd
    )
