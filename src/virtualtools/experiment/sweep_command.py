"""``vtools sensitivity``: one parameter varied at a time (S5, Fig. S2), played by the runner and
scored against people (experiment/sweeps.py)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ..cli_support import LAUNCH_SWAP_HELP, in_range, writable_folder
from ..world.files import LAUNCH_SWAP_DEFAULT


def sensitivity_cmd(
    param: Annotated[str, typer.Option("--param", help="The SSUP parameter to vary (a field of SSUPConfig).")],
    values: Annotated[str, typer.Option("--values", help="Comma-separated values, e.g. 0.5,0.7,0.9.")],
    levels: Annotated[list[Path], typer.Option("--levels", help="Level files or folders; repeatable.")],
    out: Annotated[Path, typer.Option("--out", help="Folder for one run file per value, the table and the plot.")],
    humans: Annotated[Path, typer.Option("--humans", help="People's placements (FullGameSuccessData.csv format).")],
    agent: Annotated[str, typer.Option("--agent", help="ssup, prior_sim, prior_update or sim_update.")] = "ssup",
    runs: Annotated[int, typer.Option("--runs", callback=in_range(1), help="Runs per level and value.")] = 50,
    config: Annotated[
        Path | None, typer.Option("--config", help="The other parameters (JSON or TOML); fitted ones otherwise.")
    ] = None,
    seed: Annotated[int, typer.Option("--seed", callback=in_range(0), help="The sweeps' seed.")] = 0,
    executor: Annotated[str, typer.Option("--executor", help="serial, pool, N processes, or ray.")] = "serial",
    resume: Annotated[bool, typer.Option("--resume", help="Continue an interrupted sweep in OUT.")] = False,
    replicates: Annotated[
        int, typer.Option("--replicates", callback=in_range(0), help="Bootstrap replicates for the CIs.")
    ] = 1000,
    launch_swap: Annotated[
        bool, typer.Option("--launch-swap/--no-launch-swap", help=LAUNCH_SWAP_HELP)
    ] = LAUNCH_SWAP_DEFAULT,
) -> None:
    """Vary one parameter (Fig. S2): total ABCS with its CI per value, a table and the plot."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    from ..world.executors import close_shared
    from .runner import load_config, load_levels
    from .sweeps import parse_values, sensitivity_sweep

    vals = parse_values(param, values)
    base = load_config(config) if config else None
    writable_folder(out)
    lv = load_levels(levels, launch_swap=launch_swap)
    try:
        with Progress(
            TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn()
        ) as bar:
            tasks = {v: bar.add_task(f"{param}={v}", total=None) for v in vals}
            result, table, figure = sensitivity_sweep(
                agent,
                param,
                vals,
                lv,
                runs,
                out,
                humans,
                base=base,
                seed=seed,
                executor=int(executor) if executor.isdigit() else executor,
                resume=resume,
                replicates=replicates,
                progress=lambda v, d, t: bar.update(tasks[v], completed=d, total=t),
            )
    finally:
        close_shared()
    for p in result.points:
        typer.echo(f"{param}={p.value}: total ABCS {p.total_abcs:.2f} [{p.ci[0]:.2f}, {p.ci[1]:.2f}]")
    typer.echo(f"wrote {table} and {figure}")


def register(app: typer.Typer) -> None:
    app.command("sensitivity")(sensitivity_cmd)
