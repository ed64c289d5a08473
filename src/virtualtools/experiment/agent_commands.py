"""The agent commands: ``vtools run`` (an agent played many times on many levels), ``vtools guessing-stats``,
``vtools train-dqn``, ``vtools plot-dqn`` and ``vtools explain``; here, above agents/, because they drive the runner."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

from ..agents.base import MAX_ATTEMPTS
from ..cli_support import LAUNCH_SWAP_HELP, executor_arg
from ..errors import VirtualToolsError
from ..world.files import LAUNCH_SWAP_DEFAULT

console = Console(stderr=True)


def run_cmd(
    agent: Annotated[str, typer.Option(help="ssup, prior_sim, prior_update, sim_update, paramtune, dqn or guessing")],
    levels: Annotated[list[Path], typer.Option("--levels", help="Level files or folders; repeat for several")],
    out: Annotated[Path, typer.Option(help="The run file to write (CSV, published model-file columns first)")],
    runs: Annotated[int, typer.Option(min=1, help="Runs per level")] = 250,
    config: Annotated[
        Path | None,
        typer.Option(
            help=(
                "Agent parameters (JSON or TOML): SSUP's (fitted where absent); paramtune adds "
                "TuneConfig's; dqn: model, temperature, learning_rate, update, exclude_last"
            )
        ),
    ] = None,
    seed: Annotated[int, typer.Option(min=0, help="The sweep's seed; each run's seed derives from it")] = 0,
    attempts: Annotated[int, typer.Option(min=1, help="Placements before a run counts as unsolved")] = MAX_ATTEMPTS,
    executor: Annotated[str, typer.Option(help="serial, pool, a number of processes, or ray")] = "serial",
    resume: Annotated[bool, typer.Option(help="Continue an interrupted sweep in OUT")] = False,
    launch_swap: Annotated[bool, typer.Option(help=LAUNCH_SWAP_HELP)] = LAUNCH_SWAP_DEFAULT,
) -> None:
    """Play an agent RUNS times on each level; one row per placement, whole runs flushed as they finish."""
    from ..world.executors import close_shared
    from .runner import load_config, load_levels, run_sweep

    try:
        params = load_config(config) if config else None
        lv = load_levels(levels, launch_swap=launch_swap)
        with Progress(
            TextColumn(f"{agent}"),
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
            TextColumn("eta"),
            TimeRemainingColumn(),
            console=console,
        ) as bar:
            task = bar.add_task("runs", total=None)

            def progress(done: int, total: int) -> None:
                bar.update(task, completed=done, total=total)

            n = run_sweep(
                agent,
                lv,
                runs,
                out,
                config=params,
                seed=seed,
                attempts=attempts,
                executor=executor_arg(executor),
                resume=resume,
                progress=progress,
            )
    except VirtualToolsError as e:
        console.print(f"[red]error:[/red] {e}")
        raise typer.Exit(1) from None
    finally:
        close_shared()
    console.print(f"{n} run(s) played; {out} holds {len(lv) * runs} runs on {len(lv)} level(s)")


def guessing_stats_cmd(
    levels: Annotated[list[Path], typer.Option("--levels", help="Level files or folders; repeat for several")],
    out: Annotated[Path, typer.Option(help="guessing_stats.csv to write (level,tool,p rows)")],
    step: Annotated[int, typer.Option(min=1, help="Grid spacing in px")] = 10,
    executor: Annotated[str, typer.Option(help="serial, pool, a number of processes, or ray")] = "serial",
    launch_swap: Annotated[bool, typer.Option(help=LAUNCH_SWAP_HELP)] = LAUNCH_SWAP_DEFAULT,
) -> None:
    """The exact guessing rate of each tool on a grid of all legal positions."""
    from ..agents.guessing import level_rate, tool_rates, write_guessing_stats
    from ..world.executors import close_shared
    from .runner import load_levels

    try:
        rates = {}
        for trial, level in load_levels(levels, launch_swap=launch_swap):
            rates[trial] = tool_rates(level, step=step, executor=executor_arg(executor))
            console.print(f"{trial}: p = {level_rate(rates[trial]):.4f}")
        write_guessing_stats(rates, out)
    except VirtualToolsError as e:
        console.print(f"[red]error:[/red] {e}")
        raise typer.Exit(1) from None
    finally:
        close_shared()


def train_dqn_cmd(
    out: Annotated[Path, typer.Option(help="The checkpoint to write (model.pt); logs, checkpoints, plot beside it")],
    templates: Annotated[
        str, typer.Option(help="Comma-separated generator templates (default: the paper's five)")
    ] = "Basic,Catapult,Shafts,Table,Towers",
    val_templates: Annotated[
        str | None, typer.Option(help="Templates to validate on (default: --templates); others give Fig. 9B's across")
    ] = None,
    train_levels: Annotated[int, typer.Option(min=1, help="Training levels per template: seeds 0..N-1")] = 900,
    val_levels: Annotated[int, typer.Option(min=0, help="Validation levels per template")] = 100,
    val_start: Annotated[int, typer.Option(min=0, help="First validation seed (the paper's split: 900)")] = 900,
    steps: Annotated[int, typer.Option(min=1, help="Training instances (the paper: 150,000)")] = 150_000,
    eps_steps: Annotated[
        int | None, typer.Option(min=1, help="Steps of the linear epsilon schedule (2/3 of steps)")
    ] = None,
    epoch: Annotated[int, typer.Option(min=1, help="Instances per point of the training curve")] = 1000,
    checkpoint_every: Annotated[int, typer.Option(min=1, help="Steps between checkpoints (and validations)")] = 10_000,
    seed: Annotated[int, typer.Option(min=0, help="Seed of the network, the schedule and the replay")] = 0,
    threads: Annotated[int, typer.Option(min=1, help="Torch CPU threads")] = 1,
    init: Annotated[
        Path | None, typer.Option(help="Continue from a checkpoint of this training (e.g. OUT's model.stepN.pt)")
    ] = None,
    resume: Annotated[
        bool, typer.Option("--resume", help="Continue from OUT's last checkpoint (OUT.stepN.pt), if there is one")
    ] = False,
    device: Annotated[
        str, typer.Option(help="Where the network runs: cpu, cuda or auto (cuda when there is one)")
    ] = "cpu",
    label: Annotated[
        str | None, typer.Option(help="What the checkpoint is, stored in it (e.g. 'brief CPU training')")
    ] = None,
) -> None:
    """Train S3's DQN on generated levels; writes OUT, checkpoints, the logs and a Fig. 9-style plot."""
    try:
        from ..agents import dqn  # first: without torch this raises the error that says how to install it
        from ..agents.dqn_figures import plot_training
        from ..agents.dqn_train import TrainConfig, generated_levels, train

        torch = dqn.torch
        torch.set_num_threads(threads)
        if device == "auto":
            device = "cuda" if torch.cuda.is_available() else "cpu"
        elif device not in ("cpu", "cuda") and not device.startswith("cuda:"):  # a bad command line: 2
            raise typer.BadParameter(f"--device is cpu, cuda, cuda:N or auto, got {device!r}", param_hint="--device")
        elif device != "cpu" and not torch.cuda.is_available():
            raise dqn.AgentError(f"--device {device}: torch sees no CUDA device here")
        if resume and init is None:
            init = last_checkpoint(out)
        names = [t.strip() for t in templates.split(",") if t.strip()]
        cfg = TrainConfig(
            steps=steps,
            eps_steps=eps_steps or max(1, 2 * steps // 3),
            epoch=min(epoch, steps),
            checkpoint_every=checkpoint_every,
            seed=seed,
        )
        with Progress(
            TextColumn("{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
            TextColumn("eta"),
            TimeRemainingColumn(),
            TextColumn("{task.fields[note]}"),
            console=console,
        ) as bar:
            vnames = [t.strip() for t in (val_templates or templates).split(",") if t.strip()]
            n_lv = len(names) * train_levels + len(vnames) * val_levels
            gen = bar.add_task("levels", total=n_lv, note="generated or read from the cache")
            tr = generated_levels(names, range(train_levels), lambda: bar.advance(gen))
            va = generated_levels(vnames, range(val_start, val_start + val_levels), lambda: bar.advance(gen))
            task = bar.add_task("train", total=steps, note="")

            def progress(step: int, rec: dict) -> None:
                note = f"reward {rec['reward_all']:+.3f} loss {rec['loss']:.3f} eps {rec['epsilon']:.2f}" if rec else ""
                bar.update(task, completed=step, note=note)

            info = {"label": label or f"vtools train-dqn: {steps} steps, {train_levels} training levels per template"}
            res = train(tr, va, cfg, out, info=info, progress=progress, device=device, init=init)
        png = plot_training(res["log"], res["val"], out.with_suffix(".png"))
    except VirtualToolsError as e:
        console.print(f"[red]error:[/red] {e}")
        raise typer.Exit(1) from None
    finally:
        from ..world.executors import close_shared

        close_shared()
    console.print(f"wrote {out}, {res['log']}, {res['val']} and {png}")


def last_checkpoint(out: Path) -> Path | None:
    """The checkpoint ``OUT.stepN.pt`` beside ``out`` with the largest N (None: there is none);
    a finished training (``out`` itself written) has nothing to resume."""
    import re

    if out.exists():
        raise VirtualToolsError(f"{out} is a finished training; --steps more with --init {out} to train it further")
    steps = []
    for p in out.parent.glob(f"{out.stem}.step*.pt"):
        m = re.fullmatch(re.escape(out.stem) + r"\.step(\d+)\.pt", p.name)
        if m:
            steps.append((int(m.group(1)), p))
    return max(steps)[1] if steps else None


def plot_dqn_cmd(
    checkpoints: Annotated[
        list[Path], typer.Argument(help="Checkpoints of vtools train-dqn (one per training regime)")
    ],
    out: Annotated[Path, typer.Option(help="The PNG to write")],
    title: Annotated[str, typer.Option(help="The figure's title")] = "DQN validation accuracy by training regime",
) -> None:
    """Fig. 9B: validation accuracy per template of models trained within, across and on all templates."""
    try:
        from ..agents.dqn import load_checkpoint
        from ..agents.dqn_figures import plot_regimes

        png = plot_regimes({str(p): load_checkpoint(p)[1] for p in checkpoints}, out, title)
    except VirtualToolsError as e:
        console.print(f"[red]error:[/red] {e}")
        raise typer.Exit(1) from None
    console.print(f"wrote {png}")


def explain_cmd(
    level: Annotated[Path, typer.Option("--level", help="The level file")],
    agent: Annotated[str, typer.Option(help="ssup, prior_sim, prior_update or sim_update")] = "ssup",
    seed: Annotated[int, typer.Option(min=0, help="The sweep's seed (as vtools run --seed)")] = 0,
    run: Annotated[int, typer.Option(min=0, help="The run's index in that sweep (its Idx)")] = 0,
    config: Annotated[Path | None, typer.Option(help="SSUP parameters (JSON or TOML; fitted where absent)")] = None,
    out: Annotated[Path | None, typer.Option(help="The picture (PNG); default LEVEL-explain.png")] = None,
    gif: Annotated[bool, typer.Option("--gif", help="Also animate it, beside the picture (.gif)")] = False,
    launch_swap: Annotated[bool, typer.Option(help=LAUNCH_SWAP_HELP)] = LAUNCH_SWAP_DEFAULT,
) -> None:
    """What SSUP thought in one run (Figs. 3-4): for each placement, the proposals it imagined with
    their rewards, its policy per tool before and after the update, the counterfactuals, and the
    placement taken. The run is the one vtools run --seed SEED writes as Idx RUN."""
    from ..agents.explain import animate_explanation, draw_explanation, explain
    from ..agents.ssup import VARIANTS, SSUPConfig
    from ..cli_support import writable_file
    from ..world import load_level
    from ..world.files import release_trial
    from .runner import check_playable, load_config

    if agent not in VARIANTS:
        raise typer.BadParameter(f"explain plays SSUP and its ablations: {sorted(VARIANTS)}", param_hint="--agent")
    lv = load_level(level)
    trial = release_trial(level.stem, launch_swap)
    check_playable(agent, trial, lv)
    params = SSUPConfig.fitted().to_dict() | (load_config(config) if config else {})
    target = writable_file(out or level.with_name(f"{level.stem}-explain.png"))
    expl = explain(lv, trial, agent=agent, seed=seed, run=run, config=SSUPConfig.from_dict(params, str(config)))
    for step in expl.steps:
        tool, (x, y) = step.action
        verdict = "solved" if step.success else f"reward {step.reward:+.3f}"
        typer.echo(
            f"placement {step.index}: {tool} at ({x:.1f}, {y:.1f}) -> {verdict}; {len(step.proposals)} proposals "
            f"imagined, taken as {step.why}; {len(step.counterfactuals)} counterfactuals"
        )
    draw_explanation(expl, target)
    typer.echo(str(target))
    if gif:
        typer.echo(str(animate_explanation(expl, target.with_suffix(".gif"))))


def register(app: typer.Typer) -> None:
    app.command("explain")(explain_cmd)
    app.command("run")(run_cmd)
    app.command("guessing-stats")(guessing_stats_cmd)
    app.command("train-dqn")(train_dqn_cmd)
    app.command("plot-dqn")(plot_dqn_cmd)
