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
from ..world.files import LAUNCH_SWAP, LAUNCH_SWAP_DEFAULT, find_level_files, release_trial
from ..world.versions import engine_version

console = Console()
DEFAULT_LEVEL = "Bridge_A"  # a bundled level on which runs differ: some solve at once, some search


def demo(
    level: Annotated[str, typer.Option(help="A bundled level's name or a level file")] = DEFAULT_LEVEL,
    runs: Annotated[int, typer.Option(callback=in_range(1, 250), help="SSUP runs to play")] = 5,
    seed: Annotated[int, typer.Option(callback=in_range(0, 2**32 - 1), help="The runs' seed")] = 0,
    out: Annotated[Path, typer.Option(help="The picture to write (PNG)")] = Path("demo.png"),
    humans: Annotated[
        Path | None, typer.Option(help="People's data (FullGameSuccessData.csv) to compare with, for a paper level")
    ] = None,
    trial: Annotated[
        str | None,
        typer.Option(help="The level's name in --humans (default: the file's name, after the Launch swap)"),
    ] = None,
    launch_swap: Annotated[
        bool, typer.Option("--launch-swap/--no-launch-swap", help=LAUNCH_SWAP_HELP)
    ] = LAUNCH_SWAP_DEFAULT,
) -> None:
    """SSUP plays a level a few times: its attempts, people's where there are people's, and a
    picture of its placements and a solving trajectory."""
    from ..agents import SSUPConfig
    from .demo import outcomes, run_demo

    path = Path(level) if level.endswith(".json") else SUITE_DIR / f"{level}.json"
    if not path.is_file():
        names = sorted(p.stem for p in SUITE_DIR.glob("*.json"))
        raise CliError(f"no level {level!r}: give a level file or one of the bundled levels {names}")
    writable_file(out)
    lv = load_level(path)
    # A release file is named after the trial people played on it (the Launch swap), as in run.
    name = trial or release_trial(path.stem, launch_swap)
    people = None
    if humans is not None:
        from ..analysis.loading import read_people

        data = read_people(humans)
        if name not in data.outcomes:
            raise CliError(f"{humans} has no level {name!r}; use --trial to name it (levels: {data.levels[:6]}...)")
        people = data.outcomes[name]
    console.print(f"SSUP plays [bold]{name}[/bold] {runs} times (engine: {engine_version()})")
    with progress("playing", runs) as advance:
        cfg = SSUPConfig.fitted()
        result = run_demo(lv, name, runs=runs, seed=seed, out=out, config=cfg, on_run=lambda: advance(1))
    table = Table(title=f"SSUP on {name}")
    for col in ("run", "attempts", "solved", "placements (tool at x, y; * = success)", "imagined sims"):
        table.add_column(col)
    for i, run in enumerate(result.runs):
        places = ", ".join(f"{a.tool}@({a.position[0]:.0f},{a.position[1]:.0f}){'*' if a.success else ''}" for a in run)
        table.add_row(str(i), str(len(run)), "yes" if result.solved[i] else "no", places, str(run[-1].simulations))
    console.print(table)
    model = outcomes(result.total_attempts)
    rows = [("SSUP (this demo)", model)] + ([("people", people)] if people is not None else [])
    summary = Table(title="accuracy and attempts, as the paper counts them")
    for col in ("who", "n", "accuracy", "mean attempts"):
        summary.add_column(col)
    for who, o in rows:
        summary.add_row(who, str(o.n), f"{o.accuracy():.2f}", f"{o.mean_attempts():.2f}")
    console.print(summary)
    if people is None:
        console.print("(no people's data for this level: pass --humans and a paper level to compare)")
    console.print(f"picture: {result.picture}")


def check_suite(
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
    app.command("check-suite")(check_suite)
    app.command("replay-humans")(replay_humans_cmd)
