"""``vtools fit``: an agent's parameters fitted to people (experiment/fit.py; docs/fitting.md)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ..cli_support import LAUNCH_SWAP_HELP, CliError, echo_err
from ..world.files import LAUNCH_SWAP_DEFAULT


def fit_cmd(
    levels: Annotated[list[Path], typer.Option("--levels", help="Level files or folders; repeat for several")],
    humans: Annotated[Path, typer.Option(help="People's placements (FullGameSuccessData.csv)")],
    out: Annotated[Path, typer.Option(help="The search's folder (its state, records and results)")],
    agent: Annotated[str, typer.Option(help="ssup, prior_sim, prior_update or sim_update")] = "ssup",
    params: Annotated[
        str | None, typer.Option(help="Parameters to fit, comma-separated (default: all ten of SSUP's)")
    ] = None,
    budget: Annotated[int, typer.Option(min=1, help="Candidates to finish (pruned ones count)")] = 60,
    fidelities: Annotated[str, typer.Option(help="Runs per level at each fidelity, increasing")] = "8,32,125",
    eta: Annotated[int, typer.Option(min=2, help="Successive halving: the best 1/eta go on")] = 3,
    seed: Annotated[int, typer.Option(min=0, help="The runs' seed (every candidate plays the same)")] = 0,
    config: Annotated[
        Path | None, typer.Option(help="Parameters held fixed (JSON or TOML; SSUP's fitted ones where absent)")
    ] = None,
    executor: Annotated[str, typer.Option(help="serial, pool, a number of processes, or ray")] = "serial",
    resume: Annotated[bool, typer.Option(help="Continue the search in OUT")] = False,
    launch_swap: Annotated[bool, typer.Option(help=LAUNCH_SWAP_HELP)] = LAUNCH_SWAP_DEFAULT,
) -> None:
    """Fit an agent's parameters to people: a joint search (Optuna TPE), multi-fidelity
    (successive halving over runs per level), common random numbers, resumable (--resume)."""
    from ..agents.command import _executor
    from ..world.executors import close_shared
    from .fit import Search, check_fidelities, parse_params, run_search
    from .runner import load_config, load_levels

    try:
        fid = check_fidelities([int(f) for f in fidelities.split(",") if f.strip()])
    except ValueError:
        raise CliError(f"--fidelities is runs per level, comma-separated (e.g. 8,32,125), got {fidelities!r}") from None
    base = load_config(config) if config else None
    search = Search(agent, load_levels(levels, launch_swap=launch_swap), humans, out, params=parse_params(params),
                    fidelities=fid, eta=eta, seed=seed, base=base, executor=_executor(executor))  # fmt: skip

    def report(done, total, best):
        where = f"best so far {best.value:.3f} (candidate {best.number}, {best.runs} runs per level)" if best else ""
        echo_err(f"fit: {done}/{total} candidates finished {where}".rstrip())

    try:
        result = run_search(search, budget, resume=resume, progress=report)
    finally:
        close_shared()
    typer.echo(f"chosen: candidate {result.best.number}, total ABCS {result.best.value:.3f} on "
               f"{result.best.runs} runs per level")  # fmt: skip
    for name in search.params:
        typer.echo(f"  {name} = {result.best.params[name]!r}")
    typer.echo(f"wrote {out / 'fitted.json'}, {out / 'search.csv'}, {out / 'noise.json'}, {out / 'search.png'}")


def register(app: typer.Typer) -> None:
    app.command("fit")(fit_cmd)
