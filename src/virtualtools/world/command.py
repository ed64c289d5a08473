"""World commands: simulate, replay-humans, levels."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from ..errors import VirtualToolsError
from .level import load_level
from .objects import Container, Goal
from .replay import ORIGINAL_RELEASE_MAP, read_humans, replay_humans
from .simulate import simulate

console = Console()


def _fail(e: Exception) -> None:
    console.print(f"[red]error:[/red] {e}")
    raise typer.Exit(2)


def parse_at(text: str) -> tuple[float, float]:
    try:
        x, y = (float(v) for v in text.split(","))
    except ValueError:
        raise typer.BadParameter(f"expected X,Y (two numbers), got {text!r}") from None
    return x, y


def simulate_cmd(
    level_file: Annotated[Path, typer.Argument(help="A level in the original JSON format")],
    tool: Annotated[str, typer.Option("--tool", help="Tool name, e.g. obj1")],
    at: Annotated[str, typer.Option("--at", help="Placement X,Y in world coordinates (y up)")],
    max_time: Annotated[float, typer.Option(help="World seconds to simulate")] = 20.0,
    as_json: Annotated[bool, typer.Option("--json", help="Print the outcome as JSON")] = False,
    full: Annotated[bool, typer.Option(help="Run the full horizon, no early stop")] = False,
) -> None:
    """Simulate one placement and print the outcome."""
    try:
        level = load_level(level_file)
        out = simulate(level, tool, parse_at(at), max_time=max_time, path=False, stop_early=not full)
    except VirtualToolsError as e:
        _fail(e)
    record = {
        "level": level.name,
        "tool": tool,
        "position": list(parse_at(at)),
        "legal": out.legal,
        "reason": out.reason.value if out.reason else None,
        "blocker": out.blocker,
        "success": out.success,
        "time": out.time,
        "min_distance": out.min_distance,
        "stopped_early": out.stopped_early,
    }
    if as_json:
        print(json.dumps(record))
        return
    if not out.legal:
        console.print(f"{level.name} {tool} at {at}: [yellow]illegal[/yellow] ({out.reason.value}: {out.blocker})")
        return
    verdict = "[green]success[/green]" if out.success else "[red]failure[/red]"
    console.print(
        f"{level.name} {tool} at {at}: {verdict} at t = {out.time:.1f} s, min distance {out.min_distance:.2f} px"
    )


def replay_humans_cmd(
    levels: Annotated[list[Path], typer.Option("--levels", help="Folder(s) of level files; repeat for several")],
    humans: Annotated[
        Path, typer.Option("--humans", help="Human placements CSV (ID, Trial, Tool, PosX, PosY, SuccessPlace)")
    ],
    json_out: Annotated[Path | None, typer.Option("--json", help="Write every placement's result here")] = None,
    map_: Annotated[list[str], typer.Option("--map", help="TRIAL=FILE_STEM: play a trial on another file")] = [],  # noqa: B006
    original_release: Annotated[
        bool, typer.Option(help="Apply the original release's Launch_A/Launch_B file swap (ENGINE-FIDELITY 3.2)")
    ] = False,
    workers: Annotated[int, typer.Option(help="Processes to use (1 = this process)")] = 1,
    full: Annotated[bool, typer.Option(help="Run every placement the full 20 s, no early stop")] = False,
) -> None:
    """Replay recorded human placements and compare outcomes with the record."""
    trial_map = dict(ORIGINAL_RELEASE_MAP) if original_release else {}
    for m in map_:
        if "=" not in m:
            raise typer.BadParameter(f"--map takes TRIAL=FILE_STEM, got {m!r}")
        k, v = m.split("=", 1)
        trial_map[k] = v
    try:
        df = read_humans(humans)
        with Progress(
            TextColumn("replaying"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(), console=console
        ) as bar:
            task = bar.add_task("replay", total=len(df))
            result = replay_humans(
                df,
                levels,
                trial_map=trial_map,
                executor=workers if workers > 1 else None,
                stop_early=not full,
                progress=lambda n: bar.advance(task, n),
            )
    except VirtualToolsError as e:
        _fail(e)
    table = Table(title="Human placements replayed")
    for col in ("trial", "file", "placements", "human succ.", "engine succ.", "illegal", "agree"):
        table.add_column(col, justify="right" if col not in ("trial", "file") else "left")
    for trial, r in result.per_level().iterrows():
        table.add_row(
            trial,
            r["level_file"],
            *(str(int(r[c])) for c in ("placements", "human_successes", "engine_successes", "illegal", "agree")),
        )
    console.print(table)
    console.print(f"agreement: [bold]{result.agreement}/{result.total}[/bold] recorded outcomes reproduced")
    for _, d in result.disagreements().iterrows():
        console.print(
            f"  differs: {d['subject']} {d['trial']} {d['tool']} ({d['x']}, {d['y']}): human {d['human_success']}"
        )
    if json_out:
        json_out.write_text(result.rows.to_json(orient="records", indent=1))
        console.print(f"wrote {json_out}")


def levels_cmd(folder: Annotated[Path, typer.Argument(help="A folder of level files")]) -> None:
    """List the levels in a folder: objects, goal and tools."""
    files = sorted(folder.glob("*.json"))
    if not files:
        _fail(VirtualToolsError(f"{folder}: no .json level files"))
    table = Table(title=str(folder))
    for col in ("level", "objects", "dynamic", "blocks", "goal condition", "goal", "target", "tools"):
        table.add_column(col)
    for f in files:
        try:
            lv = load_level(f)
        except VirtualToolsError as e:
            table.add_row(f.stem, f"[red]{e}[/red]", "", "", "", "", "", "")
            continue
        g = lv.gcond
        goal_kind = ""
        if g and g.goal in lv.objects:
            o = lv.objects[g.goal]
            moving = isinstance(o, Container | Goal) and o.is_dynamic(lv.default_density)
            goal_kind = f"{g.goal} ({o.TYPE}{', moving' if moving else ''})"
        target = ", ".join(g.targets) if g else ""
        tools = "; ".join(f"{n}:{'+'.join(str(len(p)) for p in lv.tools[n])}" for n in lv.tool_order)
        table.add_row(
            f.stem,
            str(len(lv.objects)),
            str(len(lv.dynamic_objects())),
            str(len(lv.blocks)),
            f"{g.type} ({g.duration:g} s)" if g else "none",
            goal_kind,
            target,
            tools,
        )
    console.print(table)


def register(app: typer.Typer) -> None:
    app.command("simulate")(simulate_cmd)
    app.command("replay-humans")(replay_humans_cmd)
    app.command("levels")(levels_cmd)
