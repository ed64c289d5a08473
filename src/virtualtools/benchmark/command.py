"""``vtools evaluate``, ``vtools compare`` and ``vtools baseline``: the benchmark's scorer, its
paired tests and its two exact baselines (docs/leaderboard.md)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated

import typer

from ..cli_support import CliError, stderr
from .setups import SETUP_NAMES, load_setups

SETUP_HELP = f"The evaluation setup: one of {', '.join(SETUP_NAMES)}."
LEVELS_HELP = "The folder holding the levels with people's data (Original/, Fork/), e.g. ../shared/tool-games/levels."
HUMANS_HELP = "People's placements (FullGameSuccessData.csv) for the human-fit metrics."


def _setup_of(path: Path) -> str:
    import pandas as pd

    from .scoring import LogError

    try:
        first = pd.read_csv(path, dtype=str, nrows=1)
    except FileNotFoundError:
        raise LogError(f"{path}: no such file") from None
    except (OSError, ValueError, pd.errors.ParserError) as e:
        raise LogError(f"{path}: not a readable CSV file ({e})") from None
    if "setup" not in first.columns or first.empty:
        raise LogError(f"{path}: no 'setup' column or no rows; give --setup")
    return str(first["setup"].iloc[0]).strip()


def _check_setup(name: str) -> str:
    if name not in SETUP_NAMES:
        raise CliError(f"no setup {name!r}; the setups are {', '.join(SETUP_NAMES)}")
    return name


def _write_json(result, path: Path | None) -> None:
    if path is None:
        return
    clean = lambda v: None if isinstance(v, float) and not math.isfinite(v) else v  # noqa: E731
    from .. import engine_version

    setups = load_setups()
    source = Path(result.source).name if Path(result.source).suffix == ".csv" else result.source
    data = {
        "setup": result.setup,
        "source": source,  # a log by its file name: no machine path in a file one may commit
        "setups_version": setups.version,
        "setups_hash": setups.hash,
        "engine": engine_version(),
        "summary": {k: {"mean": clean(m), "sd": clean(s)} for k, (m, s) in result.summary().items()},
        "folds": {int(f): {k: clean(float(v)) for k, v in row.items()} for f, row in result.per_fold.iterrows()},
        "notes": result.notes,
    }
    path.write_text(json.dumps(data, indent=1) + "\n")


def evaluate(
    runs: Annotated[Path, typer.Option("--runs", help="The attempt log (CSV) to score.")],
    setup: Annotated[str | None, typer.Option("--setup", help=SETUP_HELP + " Default: the log's.")] = None,
    humans: Annotated[Path | None, typer.Option("--humans", help=HUMANS_HELP)] = None,
    partial: Annotated[bool, typer.Option("--partial", help="Score the folds present instead of refusing.")] = False,
    json_out: Annotated[Path | None, typer.Option("--json", help="Also write the scores to this JSON file.")] = None,
) -> None:
    """Score an attempt log on a frozen setup: mean ± sd over the folds."""
    from .scoring import score_log

    name = _check_setup(setup or _setup_of(runs))
    result = score_log(runs, load_setups(), name, people=humans, partial=partial)
    typer.echo(result.table())
    for note in result.notes:
        typer.echo(note, err=True)
    _write_json(result, json_out)


def compare_cmd(
    a: Annotated[Path, typer.Argument(help="The first attempt log.")],
    b: Annotated[Path, typer.Argument(help="The second attempt log (differences are B - A).")],
    setup: Annotated[str | None, typer.Option("--setup", help=SETUP_HELP + " Default: the logs'.")] = None,
) -> None:
    """Paired tests (t-test, Wilcoxon) of two attempt logs on one setup, over folds and levels."""
    from .paired import paired, table
    from .scoring import LogError, score_log

    names = {p: _setup_of(p) for p in (a, b)} if setup is None else {a: setup, b: setup}
    if len(set(names.values())) > 1:
        raise LogError(f"{a} is a log of {names[a]!r} but {b} of {names[b]!r}")
    name = _check_setup(names[a])
    setups = load_setups()
    ra, rb = score_log(a, setups, name), score_log(b, setups, name)
    typer.echo(f"{name}: A = {a}, B = {b}")
    typer.echo(table(paired(ra, rb), a.stem, b.stem))
    for note in ra.notes + rb.notes:
        typer.echo(note, err=True)


def baseline(
    kind: Annotated[
        str,
        typer.Argument(
            help="random (exact, from the guessing rates), ranking (cache ranking), sb3 (PPO over the ranking's "
            "candidates; the ml extra), people (their own row), "
            "or an agent of vtools run (ssup, prior_sim, prior_update, sim_update, guessing)."
        ),
    ],
    setup: Annotated[str, typer.Option("--setup", help=SETUP_HELP)],
    levels: Annotated[Path | None, typer.Option("--levels", help=LEVELS_HELP)] = None,
    humans: Annotated[Path | None, typer.Option("--humans", help=HUMANS_HELP)] = None,
    out: Annotated[Path | None, typer.Option("--out", help="ranking and agents: write the attempt log here.")] = None,
    per_tool: Annotated[int, typer.Option("--per-tool", min=1, help="ranking, sb3: candidates per tool slot.")] = 50,
    seed: Annotated[
        int,
        typer.Option(
            "--seed", min=0, help="ranking, sb3: the candidates' seed (sb3: + fold for PPO); agents: the runs'."
        ),
    ] = 0,
    steps: Annotated[int, typer.Option("--steps", min=1, help="sb3: PPO training steps per fold.")] = 20_000,
    runs: Annotated[int, typer.Option("--runs", min=1, help="agents: runs per fold and level.")] = 1,
    executor: Annotated[str, typer.Option(help="serial, pool, a number of processes, or ray")] = "serial",
    json_out: Annotated[Path | None, typer.Option("--json", help="Also write the scores to this JSON file.")] = None,
) -> None:
    """A reference row on every fold of a setup: ``random`` prints the exact expected scores,
    ``people`` people's own; ``ranking`` and the agents play, write their log (--out) and score it."""
    from ..agents.command import _executor
    from ..experiment.runner import AGENTS
    from ..world.executors import close_shared
    from .agents import agent_log
    from .baselines import people_result, random_baseline, ranking_log
    from .scoring import score_log

    name = _check_setup(setup)
    setups = load_setups()
    if kind not in ("random", "ranking", "sb3", "people", *AGENTS):
        raise CliError(f"no baseline {kind!r}; the baselines are random, ranking, sb3, people and {', '.join(AGENTS)}")
    if kind in ("ranking", "sb3", *AGENTS) and out is None:
        raise CliError(f"{kind} plays the levels and writes an attempt log: give --out FILE")
    if kind == "people" and humans is None:
        raise CliError("people's row needs --humans (FullGameSuccessData.csv)")
    if kind != "people" and setups.needs_people(name) and levels is None:
        raise CliError(
            f"setup {name!r} tests levels with people's data: give --levels (e.g. ../shared/tool-games/levels)"
        )
    ex = _executor(executor)
    try:
        if kind == "random":
            result = random_baseline(setups, name, people_levels=levels, people=humans, executor=ex,
                                     progress=lambda n, p: stderr.print(f"{n}: p = {p:.4f}"))  # fmt: skip
        elif kind == "people":
            result = people_result(setups, name, humans)
        else:
            if kind == "ranking":
                log = ranking_log(setups, name, per_tool=per_tool, seed=seed, people_levels=levels, executor=ex,
                                  progress=lambda n: stderr.print(f"{n}: simulated"))  # fmt: skip
            elif kind == "sb3":
                from .sb3_agent import sb3_log

                log = sb3_log(setups, name, per_tool=per_tool, seed=seed, steps=steps, people_levels=levels,
                              executor=ex, progress=stderr.print)  # fmt: skip
            else:
                log = agent_log(kind, setups, name, runs=runs, seed=seed, people_levels=levels, executor=ex)
            log.to_csv(out, index=False)
            result = score_log(out, setups, name, people=humans)
            result.notes += log.attrs.get("notes", [])
    finally:
        close_shared()
    typer.echo(result.table())
    for note in result.notes:
        typer.echo(note, err=True)
    _write_json(result, json_out)


def register(app: typer.Typer) -> None:
    app.command("evaluate")(evaluate)
    app.command("compare")(compare_cmd)
    app.command("baseline")(baseline)
