"""``vtools demo`` (the bundled suite, simulated) and ``vtools replay-humans`` (people's
placements replayed through the engine)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from ..cli_support import LAUNCH_SWAP_HELP, CliError, in_range, progress, writable_file
from ..levels import SUITE_DIR
from ..world import load_level, simulate
from ..world.files import LAUNCH_SWAP, LAUNCH_SWAP_DEFAULT, find_level_files

console = Console()


def demo(
    levels: Annotated[Path, typer.Option(help="Folder of levels with certified placements in their meta")] = SUITE_DIR,
) -> None:
    """Simulate each bundled level's certified solutions and failures and print the outcomes."""
    files = sorted(find_level_files([levels]).values())
    if not files:
        raise CliError(f"no levels in {levels}")
    table = Table(title=f"{len(files)} bundled levels: certified solutions and failures, simulated")
    for col in ("level", "concept", "placement", "expected", "outcome", "time (s)", "min dist (px)"):
        table.add_column(col)
    agree = total = 0
    with progress("simulating", len(files)) as advance:
        for f in files:
            level = load_level(f)
            meta = level.meta
            sols, fails = meta.get("solutions", [])[:1], meta.get("failures", [])[:1]
            cases = [(p, True) for p in sols] + [(p, False) for p in fails]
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
            advance(1)
    console.print(table)
    console.print(f"{agree}/{total} placements behave as certified")
    if agree != total:
        raise typer.Exit(1)


def replay_humans_cmd(
    levels: Annotated[list[Path], typer.Option("--levels", help="Folder(s) of level files; repeat for several")],
    humans: Annotated[
        Path, typer.Option("--humans", help="Human placements CSV (ID, Trial, Tool, PosX, PosY, SuccessPlace)")
    ],
    json_out: Annotated[Path | None, typer.Option("--json", help="Write every placement's result here")] = None,
    map_: Annotated[list[str], typer.Option("--map", help="TRIAL=FILE_STEM: play a trial on another file")] = [],  # noqa: B006
    launch_swap: Annotated[
        bool, typer.Option("--launch-swap/--no-launch-swap", help=LAUNCH_SWAP_HELP)
    ] = LAUNCH_SWAP_DEFAULT,
    workers: Annotated[int, typer.Option(callback=in_range(1), help="Processes to use (1 = this process)")] = 1,
    full: Annotated[bool, typer.Option(help="Run every placement the full 20 s, no early stop")] = False,
) -> None:
    """Replay recorded human placements and compare outcomes with the record."""
    from .replay import read_humans, replay_humans  # noqa: PLC0415 (pandas only for this command)

    trial_map = dict(LAUNCH_SWAP) if launch_swap else {}
    for m in map_:
        k, sep, v = m.partition("=")
        if not sep or not k or not v:
            raise typer.BadParameter(f"expected TRIAL=FILE_STEM, got {m!r}", param_hint="--map")
        trial_map[k] = v
    if json_out:
        writable_file(json_out, "--json")
    df = read_humans(humans)
    with progress("replaying", len(df)) as advance:
        result = replay_humans(
            df,
            levels,
            trial_map=trial_map,
            executor=workers if workers > 1 else None,
            stop_early=not full,
            progress=advance,
        )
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
        json_out.write_text(result.to_json())
        console.print(f"wrote {json_out}")


def register(app: typer.Typer) -> None:
    app.command("demo")(demo)
    app.command("replay-humans")(replay_humans_cmd)
