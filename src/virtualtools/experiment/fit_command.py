"""``vtools fit``: an agent's parameters fitted to people (experiment/fit.py; docs/fitting.md)."""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Annotated

import typer

from ..cli_support import LAUNCH_SWAP_HELP, CliError, echo_err, executor_arg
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
    start: Annotated[
        str | None,
        typer.Option(
            help=(
                "The first candidate: fitted (the agent's fitted values), defaults (their unfitted "
                "starting guesses) or a configuration file (e.g. another search's fitted.json); "
                "default fitted, and defaults with --cv"
            )
        ),
    ] = None,
    executor: Annotated[str, typer.Option(help="serial, pool, a number of processes, or ray")] = "serial",
    resume: Annotated[bool, typer.Option(help="Continue the search in OUT")] = False,
    cv: Annotated[
        int | None, typer.Option(help="K-fold cross-validation over levels instead of one fit (K >= 2)")
    ] = None,
    sensitivity_points: Annotated[
        int, typer.Option(min=0, help="Values per parameter in the sensitivity around the optimum (0: none)")
    ] = 5,
    sensitivity_runs: Annotated[
        int | None, typer.Option(min=1, help="Runs per level in the sensitivity (default: the second-highest fidelity)")
    ] = None,
    ablations: Annotated[
        bool,
        typer.Option(
            help=(
                "Then play SSUP's three ablations at the optimum (highest fidelity) and say whether "
                "each fits people worse (ablations.csv)"
            )
        ),
    ] = False,
    ablations_among: Annotated[
        int,
        typer.Option(
            min=1,
            help=(
                "With --ablations: choose the best of the N best candidates (highest fidelity) whose "
                "three ablations all fit people worse, CIs apart; the unconstrained best stays in the record"
            ),
        ),
    ] = 1,
    launch_swap: Annotated[bool, typer.Option(help=LAUNCH_SWAP_HELP)] = LAUNCH_SWAP_DEFAULT,
) -> None:
    """Fit an agent's parameters to people: a joint search (Optuna TPE), multi-fidelity
    (successive halving over runs per level), common random numbers, resumable (--resume); then
    the sensitivity around the optimum (Fig. S2). With --cv K: a K-fold cross-validation over
    levels instead (each fold fitted on the others, scored on its own levels)."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from ..world.executors import close_shared
    from .fit import Search, check_fidelities, parse_params, run_search
    from .fit_outputs import run_sensitivity, write_outputs
    from .runner import load_config, load_levels

    try:
        fid = check_fidelities([int(f) for f in fidelities.split(",") if f.strip()])
    except ValueError:
        raise CliError(f"--fidelities is runs per level, comma-separated (e.g. 8,32,125), got {fidelities!r}") from None
    if sensitivity_points == 1:
        raise CliError("--sensitivity-points is 0 (no sensitivity) or at least 2 values per parameter")
    if ablations_among > 1 and not ablations:
        raise CliError("--ablations-among chooses by the ablation check: give --ablations too")
    if ablations and (agent != "ssup" or cv is not None):
        raise CliError("--ablations checks a fit of the full SSUP (--agent ssup), without --cv")
    base = load_config(config) if config else None
    # A cross-validation must not start from values fitted on its held-out levels (fit.py, Start).
    start = start or ("defaults" if cv is not None else "fitted")
    search = Search(agent, load_levels(levels, launch_swap=launch_swap), humans, out, params=parse_params(params),
                    fidelities=fid, eta=eta, seed=seed, base=base, executor=executor_arg(executor),
                    start=start)  # fmt: skip
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
               TextColumn("{task.fields[best]}"))  # fmt: skip

    logged: set[str] = set()

    def log_line(text, best):
        """Without a terminal (a log file) the bar is not drawn: one line per finished candidate."""
        if not sys.stderr.isatty() and text not in logged:
            logged.add(text)
            echo_err(f"{time.strftime('%H:%M:%S')} {text}; {best_text(best) or 'none complete yet'}")

    def best_text(best):
        return f"best {best.value:.3f} (candidate {best.number}, {best.runs} runs/level)" if best else ""

    try:
        with Progress(*columns, transient=False) as bar:
            if cv is not None:
                from .fit_cv import cross_validate

                tasks: dict[int, int] = {}

                def fold_report(fold, done, total, best):
                    if fold not in tasks:
                        tasks[fold] = bar.add_task(f"fold {fold}: candidates", total=total, best="")
                    bar.update(tasks[fold], completed=done, best=best_text(best))
                    log_line(f"fit: fold {fold}: {done}/{total} candidates finished", best)

                result = cross_validate(search, cv, budget, resume=resume, progress=fold_report)
            else:
                task = bar.add_task("candidates", total=budget, best="")

                def search_report(done, total, best):
                    bar.update(task, completed=done, best=best_text(best))
                    log_line(f"fit: {done}/{total} candidates finished", best)

                fitted = run_search(search, budget, resume=resume, progress=search_report)
                if not ablations:  # with --ablations the outputs wait for the check's choice
                    write_outputs(search, fitted)
                else:  # before the sensitivity: the check may choose another candidate
                    from .fit_ablations import ablation_record, check_ablations, constrained_result

                    abl: dict[str, int] = {}

                    def abl_report(label, done, total):
                        if label not in abl:
                            abl[label] = bar.add_task(f"ablation {label}", total=total, best="")
                        bar.update(abl[label], completed=done, total=total)
                        if done == total and not sys.stderr.isatty():  # a log file: one line per ablation
                            echo_err(f"{time.strftime('%H:%M:%S')} fit: ablation {label}: {total} runs played")

                    choice = check_ablations(search, fitted, among=ablations_among, progress=abl_report)
                    unconstrained = fitted
                    fitted = constrained_result(search, fitted, choice)
                    write_outputs(search, fitted, ablations=ablation_record(unconstrained, choice, ablations_among))
                if sensitivity_points:
                    bars: dict[str, int] = {}

                    def sens_report(param, value, done, total):  # one bar per parameter, value by value
                        if param not in bars:
                            bars[param] = bar.add_task("", total=total, best="")
                        bar.update(bars[param], description=f"sensitivity {param}={value}", completed=done, total=total)

                    run_sensitivity(search, fitted, points=sensitivity_points, runs=sensitivity_runs,
                                    progress=sens_report)  # fmt: skip
    finally:
        close_shared()
    if cv is not None:
        for f, r in enumerate(result.folds):
            typer.echo(f"fold {f}: chosen candidate {r.best.number}, train total ABCS {r.best.value:.3f}")
        typer.echo(f"held-out total ABCS {result.heldout_total:.3f}; in sample {result.insample_total:.3f} "
                   f"({len(result.table)} levels, {fid[-1]} runs per level)")  # fmt: skip
        typer.echo(f"wrote {out / 'cv.csv'}, {out / 'cv.json'}, {out / 'cv.png'}")
        return
    typer.echo(f"chosen: candidate {fitted.best.number}, total ABCS {fitted.best.value:.3f} on "
               f"{fitted.best.runs} runs per level")  # fmt: skip
    for name in search.params:
        typer.echo(f"  {name} = {fitted.best.params[name]!r}")
    if ablations:
        for c in choice.all_checks:
            verdict = "worse, CIs apart" if c.separated else "CIs overlap"
            typer.echo(f"  candidate {c.candidate}: ablation {c.ablation}: total ABCS {c.total_abcs:.3f} "
                       f"[{c.ci[0]:.2f}, {c.ci[1]:.2f}] against {c.full_abcs:.3f} [{c.full_ci[0]:.2f}, "
                       f"{c.full_ci[1]:.2f}]: {verdict} (paired t p = {c.paired_t_p:.2g})")  # fmt: skip
        if ablations_among > 1 and choice.chosen is None:
            echo_err(f"warning: none of the {len(choice.examined)} best candidates has all three ablations "
                     "separated; fitted.json keeps the unconstrained best")  # fmt: skip
        elif choice.chosen is not None and choice.chosen.number != unconstrained.best.number:
            typer.echo(f"  the ablations chose candidate {choice.chosen.number} over the unconstrained best "
                       f"{unconstrained.best.number} ({unconstrained.best.value:.3f})")  # fmt: skip
    extra = f", {out / 'sensitivity.csv'}, {out / 'sensitivity.png'}" if sensitivity_points else ""
    extra += f", {out / 'ablations.csv'}" if ablations else ""
    typer.echo(f"wrote {out / 'fitted.json'}, {out / 'search.csv'}, {out / 'noise.json'}, {out / 'search.png'}{extra}")


def register(app: typer.Typer) -> None:
    app.command("fit")(fit_cmd)
