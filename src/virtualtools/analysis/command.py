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


def register(app: typer.Typer) -> None:
    app.command("report")(report)
