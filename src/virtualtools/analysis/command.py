"""``vtools report``: score run files against people and write the report."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ..cli_support import LAUNCH_SWAP_HELP, in_range, writable_folder
from ..world.files import LAUNCH_SWAP_DEFAULT
from .outcomes import ABCS_NORMS, Conventions
from .report import build_report, table1_rows


def _pairs(values: list[str], option: str) -> dict[str, str]:
    out: dict[str, str] = {}
    for v in values:
        name, sep, path = v.partition("=")
        if not sep or not name or not path:
            raise typer.BadParameter(f"expected NAME=PATH, got {v!r}", param_hint=option)
        if name in out:
            raise typer.BadParameter(f"the name {name!r} is given twice", param_hint=option)
        out[name] = path
    return out


def report(
    model: Annotated[
        list[str],
        typer.Option(
            "--model",
            help="NAME=CSV: a model run file (or guessing_stats.csv); "
            "repeat for several models. The first one is drawn in the placement "
            "maps.",
        ),
    ],
    out: Annotated[Path, typer.Option("--out", help="Folder for report.md, report.html, metrics.json, figures/.")],
    humans: Annotated[
        Path | None,
        typer.Option("--humans", help="People's placements (FullGameSuccessData.csv); none: the models on their own."),
    ] = None,
    levels: Annotated[
        list[Path] | None,
        typer.Option(
            "--levels", help="Folder of level JSON files, searched recursively; repeatable; for placement maps."
        ),
    ] = None,
    level_file: Annotated[
        list[str] | None,
        typer.Option("--level-file", help="TRIAL=JSON: the file a trial was played on (wins over --levels)."),
    ] = None,
    launch_swap: Annotated[
        bool, typer.Option("--launch-swap/--no-launch-swap", help=LAUNCH_SWAP_HELP)
    ] = LAUNCH_SWAP_DEFAULT,
    replicates: Annotated[
        int, typer.Option("--replicates", callback=in_range(0), help="Bootstrap replicates (0: no CIs).")
    ] = 2000,
    seed: Annotated[int, typer.Option("--seed", callback=in_range(0, 2**32 - 1), help="Bootstrap seed.")] = 0,
    strict_time_limit: Annotated[
        bool, typer.Option("--strict-time-limit", help="Drop a first placement made after 120 s too (rule H3).")
    ] = False,
    guessing_capped: Annotated[
        bool, typer.Option("--guessing-capped", help="Score guessing like a model (rules G2, G3).")
    ] = False,
    abcs_norm: Annotated[
        str, typer.Option("--abcs-norm", help=f"ABCS normalisation, one of {list(ABCS_NORMS)}.")
    ] = "paper",
) -> None:
    """Table 1 (with bootstrap CIs), per-level table and the paper's figures, from run files; with
    --humans against people, without it the models on their own (tables, solution curves,
    placement maps, and each model tested against the first)."""
    if abcs_norm not in ABCS_NORMS:
        raise typer.BadParameter(f"expected one of {list(ABCS_NORMS)}, got {abcs_norm!r}", param_hint="--abcs-norm")
    conventions = Conventions(strict_time_limit=strict_time_limit, guessing_capped=guessing_capped, abcs_norm=abcs_norm)
    models, overrides = _pairs(model, "--model"), _pairs(level_file or [], "--level-file")
    writable_folder(out)
    # A VirtualToolsError here is printed as one line by the vtools group (cli_support).
    result = build_report(
        humans,
        models,
        out,
        level_dirs=levels or [],
        conventions=conventions,
        replicates=replicates,
        seed=seed,
        launch_swap=launch_swap,
        level_overrides=overrides,
    )
    header, rows = table1_rows(result.comparison)
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]
    for r in [header, *rows]:
        typer.echo("  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)))
    for note in result.comparison.notes:
        typer.echo(note, err=True)
    typer.echo(f"wrote {result.markdown}, {result.html}, {result.metrics}")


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

    from ..experiment.runner import load_config, load_levels
    from ..world.executors import close_shared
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
    app.command("report")(report)
    app.command("sensitivity")(sensitivity_cmd)
