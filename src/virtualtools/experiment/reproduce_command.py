"""``vtools reproduce``: the whole of Table 1 from one command (experiment/reproduce.py)."""

from __future__ import annotations

import shlex
import sys
from pathlib import Path
from typing import Annotated

import typer

from ..cli_support import CliError, in_range, stderr, writable_folder

STAGE_NAMES = {
    "ssup": "SSUP",
    "prior_sim": "Prior + Simulator",
    "prior_update": "Prior + Updating",
    "sim_update": "Simulator + Updating",
    "paramtune": "Parameter tuning",
    "dqn levels": "DQN: training levels",
    "dqn training": "DQN: training",
    "dqn": "DQN + Updating",
    "guessing": "Guessing (exact)",
    "report": "Report",
}


def _executor(name: str, address: str | None, timeout: float):
    """The executor the command line names; Ray with ``--address`` is checked to answer."""
    if address and name != "ray":
        raise typer.BadParameter("--address is the Ray cluster's; give it with --executor ray", param_hint="--address")
    if name == "ray":
        from ..world.executors import RayExecutor

        return RayExecutor(address=address, connect_timeout=timeout)
    if name.isdigit():
        return int(name)
    if name not in ("serial", "pool"):
        raise typer.BadParameter(f"expected serial, pool, a number of processes or ray, got {name!r}")
    return name


def reproduce_cmd(
    levels: Annotated[list[Path], typer.Option("--levels", help="The paper's level files or folders; repeatable.")],
    humans: Annotated[Path, typer.Option("--humans", help="People's placements (FullGameSuccessData.csv).")],
    out: Annotated[Path, typer.Option("--out", help="Folder for the run files, the DQN, the report.")],
    tier: Annotated[
        str, typer.Option("--tier", help="quick (about an hour on 2 cores) or paper (250 runs).")
    ] = "quick",
    executor: Annotated[str, typer.Option("--executor", help="serial, pool, N processes, or ray.")] = "serial",
    address: Annotated[
        str | None, typer.Option("--address", help="A Ray cluster's address (HOST:PORT); with --executor ray.")
    ] = None,
    connect_timeout: Annotated[
        float, typer.Option("--connect-timeout", callback=in_range(0.1), help="Seconds to wait for --address.")
    ] = 10.0,
    resume: Annotated[bool, typer.Option("--resume", help="Continue a stopped reproduction in OUT.")] = False,
    published: Annotated[
        Path | None, typer.Option("--published", help="The authors' model files (ssup_full.csv, ...), set beside.")
    ] = None,
    runs: Annotated[
        int | None, typer.Option("--runs", callback=in_range(1), help="Runs per level of every model (overrides).")
    ] = None,
    models: Annotated[
        str | None, typer.Option("--models", help="Comma-separated subset of the seven models (default: all).")
    ] = None,
    dqn_steps: Annotated[
        int | None, typer.Option("--dqn-steps", callback=in_range(1), help="DQN training instances (overrides).")
    ] = None,
    dqn_levels: Annotated[
        int | None, typer.Option("--dqn-levels", callback=in_range(1), help="DQN training levels per template.")
    ] = None,
    dqn_templates: Annotated[
        str | None, typer.Option("--dqn-templates", help="Comma-separated DQN training templates (the paper's five).")
    ] = None,
    guessing_step: Annotated[
        int | None, typer.Option("--guessing-step", callback=in_range(1), help="Grid step (px) of exact guessing.")
    ] = None,
    replicates: Annotated[
        int | None, typer.Option("--replicates", callback=in_range(0), help="Bootstrap replicates for the CIs.")
    ] = None,
) -> None:
    """Every model of Table 1 on the paper's levels (SSUP, its three ablations, parameter tuning,
    DQN + Updating, guessing), resumable model by model, then the report beside the paper's values."""
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    from ..world.executors import close_shared
    from .reproduce import make_plan, reproduce

    chosen = [m.strip() for m in models.split(",") if m.strip()] if models is not None else None
    plan = make_plan(
        tier,
        runs=runs,
        models=chosen,
        dqn_steps=dqn_steps,
        dqn_levels=dqn_levels,
        dqn_templates=[t.strip() for t in dqn_templates.split(",") if t.strip()] if dqn_templates else None,
        guessing_step=guessing_step,
        replicates=replicates,
    )
    if not humans.is_file():
        raise CliError(f"--humans {humans}: no such file (people's placements, FullGameSuccessData.csv)")
    writable_folder(out)
    ex = _executor(executor, address, connect_timeout)
    # The command as typed, for the record (not when called from Python, e.g. a test's runner).
    argv = sys.argv[sys.argv.index("reproduce") :] if "reproduce" in sys.argv else []
    command = "vtools " + " ".join(shlex.quote(a) for a in argv) if argv else ""
    try:
        with Progress(
            TextColumn("{task.description:<24}"),
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
            TextColumn("eta"),
            TimeRemainingColumn(),
            console=stderr,
        ) as bar:
            tasks: dict[str, int] = {}

            def progress(stage: str, done: int, total: int) -> None:
                if stage not in tasks:
                    tasks[stage] = bar.add_task(STAGE_NAMES.get(stage, stage), total=total)
                bar.update(tasks[stage], completed=done, total=total)

            result = reproduce(
                levels, humans, out, plan, executor=ex, resume=resume, published=published, progress=progress,
                command=command,
            )  # fmt: skip
    finally:
        if hasattr(ex, "close"):
            ex.close()
        close_shared()
    typer.echo(result.summary.read_text())
    typer.echo(f"wrote {result.summary} and {result.report.markdown}")


def register(app: typer.Typer) -> None:
    app.command("reproduce")(reproduce_cmd)
