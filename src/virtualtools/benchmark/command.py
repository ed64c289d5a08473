"""``vtools evaluate``, ``vtools compare`` and ``vtools baseline``: the benchmark's scorer, its
paired tests and its two exact baselines (docs/leaderboard.md)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ..cli_support import CliError, executor_arg, stderr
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


def _folds(text: str | None, setups, name: str) -> list[int] | None:
    """``--folds 0,3`` as fold indices, each checked against the setup."""
    if text is None:
        return None
    try:
        chosen = sorted({int(t) for t in text.split(",") if t.strip()})
    except ValueError:
        raise CliError(f"--folds is a comma-separated list of fold numbers, got {text!r}") from None
    if not chosen:
        raise CliError("--folds names no fold")
    for f in chosen:
        setups.fold(name, f)  # raises SetupError naming the setup's folds
    return chosen


def _check_setup(name: str) -> str:
    if name not in SETUP_NAMES:
        raise CliError(f"no setup {name!r}; the setups are {', '.join(SETUP_NAMES)}")
    return name


def _write_json(result, path: Path | None, **record) -> None:
    if path is None:
        return
    from .record import score_record, write_score

    write_score(path, score_record(result, **record))


def _command(ctx: typer.Context) -> str:
    """The command line that made this score file, as its file records it: the options given,
    ``$L``/``$H`` for the levels folder and people's file, paths relative to the working folder."""
    from .record import PLACEHOLDERS, command_line, shown_path

    words = ["vtools", ctx.info_name or "baseline"]
    for param in ctx.command.params:
        if ctx.get_parameter_source(param.name).name != "COMMANDLINE":
            continue
        value = ctx.params[param.name]
        if param.param_type_name == "argument":
            words.append(str(value))
        elif isinstance(value, bool):
            words.append(param.opts[0] if value else param.secondary_opts[0])
        else:
            shown = PLACEHOLDERS.get(param.name) or (shown_path(value) if isinstance(value, Path) else str(value))
            words += [param.opts[0], shown]
    return command_line(words)


LEVELS_VERIFY_HELP = LEVELS_HELP + " Needed to verify a generated_to_people log."
TRUST_HELP = "Score the outcomes as the log claims them, without simulating (the score is marked unverified)."
NO_CACHE_HELP = "Simulate every placement again (no verification cache read or written)."
EXECUTOR_HELP = "serial, pool, a number of processes, or ray: where the simulations run"


def _score(path: Path, setups, name: str, *, levels, humans=None, partial=False, trust=False, executor="serial",
           cache=True):  # fmt: skip
    """score_log with the verification's progress and summary on stderr; a refusal printed in full."""
    from ..world.executors import close_shared
    from .scoring import score_log
    from .verify import VerificationError

    try:
        result = score_log(path, setups, name, people=humans, partial=partial, levels=levels, trust_outcomes=trust,
                           executor=executor_arg(executor), cache=cache)  # fmt: skip
    except VerificationError as e:
        typer.echo(str(e), err=True)  # in full, one mismatch per line
        raise typer.Exit(1) from None
    finally:
        close_shared()
    if result.verification is not None:
        typer.echo(result.verification.summary(), err=True)
    return result


def evaluate(
    ctx: typer.Context,
    runs: Annotated[Path, typer.Option("--runs", help="The attempt log (CSV) to score.")],
    setup: Annotated[str | None, typer.Option("--setup", help=SETUP_HELP + " Default: the log's.")] = None,
    levels: Annotated[Path | None, typer.Option("--levels", help=LEVELS_VERIFY_HELP)] = None,
    humans: Annotated[Path | None, typer.Option("--humans", help=HUMANS_HELP)] = None,
    partial: Annotated[bool, typer.Option("--partial", help="Score the folds present instead of refusing.")] = False,
    trust_outcomes: Annotated[bool, typer.Option("--trust-outcomes", help=TRUST_HELP)] = False,
    executor: Annotated[str, typer.Option(help=EXECUTOR_HELP)] = "serial",
    no_cache: Annotated[bool, typer.Option("--no-cache", help=NO_CACHE_HELP)] = False,
    json_out: Annotated[Path | None, typer.Option("--json", help="Also write the scores to this JSON file.")] = None,
) -> None:
    """Score an attempt log on a frozen setup, every counted placement verified with the engine:
    mean ± sd over the folds."""
    name = _check_setup(setup or _setup_of(runs))
    setups = load_setups()
    result = _score(runs, setups, name, levels=levels, humans=humans, partial=partial, trust=trust_outcomes,
                    executor=executor, cache=not no_cache)  # fmt: skip
    typer.echo(result.table())
    for note in result.notes:
        typer.echo(note, err=True)
    _write_json(result, json_out, row=Path(runs).stem, agent="(a log)", config=None, seed=None, runs=None,
                command=_command(ctx), paths={"$H": humans, "$L": levels})  # fmt: skip


def compare_cmd(
    a: Annotated[Path, typer.Argument(help="The first attempt log.")],
    b: Annotated[Path, typer.Argument(help="The second attempt log (differences are B - A).")],
    setup: Annotated[str | None, typer.Option("--setup", help=SETUP_HELP + " Default: the logs'.")] = None,
    levels: Annotated[Path | None, typer.Option("--levels", help=LEVELS_VERIFY_HELP)] = None,
    trust_outcomes: Annotated[bool, typer.Option("--trust-outcomes", help=TRUST_HELP)] = False,
    executor: Annotated[str, typer.Option(help=EXECUTOR_HELP)] = "serial",
) -> None:
    """Paired tests (t-test, Wilcoxon) of two attempt logs on one setup, over folds and levels."""
    from .paired import paired, table
    from .scoring import LogError

    names = {p: _setup_of(p) for p in (a, b)} if setup is None else {a: setup, b: setup}
    if len(set(names.values())) > 1:
        raise LogError(f"{a} is a log of {names[a]!r} but {b} of {names[b]!r}")
    name = _check_setup(names[a])
    setups = load_setups()
    ra, rb = (_score(p, setups, name, levels=levels, trust=trust_outcomes, executor=executor) for p in (a, b))
    typer.echo(f"{name}: A = {a}, B = {b}")
    typer.echo(table(paired(ra, rb), a.stem, b.stem))
    for note in ra.notes + rb.notes:
        typer.echo(note, err=True)


def baseline(
    ctx: typer.Context,
    kind: Annotated[
        str,
        typer.Argument(
            help="random (exact, from the guessing rates), ranking (cache ranking), sb3 (PPO over the ranking's "
            "candidates; the ml extra), dqn (a PHYRE-style DQN over the same candidates; the ml extra), "
            "people (their own row), an agent of vtools run (ssup, prior_sim, prior_update, sim_update, "
            "guessing), or an agent of one's own as module:Class or path/to/file.py:Class (docs/leaderboard.md)."
        ),
    ],
    setup: Annotated[str, typer.Option("--setup", help=SETUP_HELP)],
    levels: Annotated[Path | None, typer.Option("--levels", help=LEVELS_HELP)] = None,
    humans: Annotated[Path | None, typer.Option("--humans", help=HUMANS_HELP)] = None,
    out: Annotated[Path | None, typer.Option("--out", help="ranking and agents: write the attempt log here.")] = None,
    config: Annotated[
        Path | None,
        typer.Option(
            "--config",
            help="agents: parameters (JSON or TOML; SSUP's fitted ones where absent); module:Class: "
            "the keyword arguments of the class.",
        ),
    ] = None,
    per_tool: Annotated[int, typer.Option("--per-tool", min=1, help="ranking, sb3, dqn: candidates per slot.")] = 50,
    seed: Annotated[
        int,
        typer.Option(
            "--seed",
            min=0,
            help="ranking, sb3, dqn: the candidates' seed (sb3, dqn: + fold for training); agents: the runs'.",
        ),
    ] = 0,
    steps: Annotated[int, typer.Option("--steps", min=1, help="sb3: PPO training steps per fold.")] = 20_000,
    runs: Annotated[int, typer.Option("--runs", min=1, help="agents: runs per fold and level.")] = 1,
    folds: Annotated[
        str | None,
        typer.Option("--folds", help="Play only these folds (e.g. 0,3), scored as a partial log; default all."),
    ] = None,
    executor: Annotated[str, typer.Option(help="serial, pool, a number of processes, or ray")] = "serial",
    json_out: Annotated[Path | None, typer.Option("--json", help="Also write the scores to this JSON file.")] = None,
) -> None:
    """A reference row on every fold of a setup: ``random`` prints the exact expected scores,
    ``people`` people's own; the others play, write their log (--out) and score it, verified
    with the engine."""
    from ..experiment.runner import AGENTS, load_config, make_agent, resolved
    from ..world.executors import close_shared
    from .agents import agent_log
    from .baselines import people_result, random_baseline, ranking_log

    name = _check_setup(setup)
    setups = load_setups()
    own = ":" in kind
    if kind not in ("random", "ranking", "sb3", "dqn", "people", *AGENTS) and not own:
        raise CliError(f"no baseline {kind!r}; the baselines are random, ranking, sb3, dqn, people, "
                       f"{', '.join(AGENTS)}, or an agent of one's own as module:Class")  # fmt: skip
    if (kind in ("ranking", "sb3", "dqn", *AGENTS) or own) and out is None:
        raise CliError(f"{kind} plays the levels and writes an attempt log: give --out FILE")
    if kind == "people" and humans is None:
        raise CliError("people's row needs --humans (FullGameSuccessData.csv)")
    if kind != "people" and setups.needs_people(name) and levels is None:
        raise CliError(
            f"setup {name!r} tests levels with people's data: give --levels (e.g. ../shared/tool-games/levels)"
        )
    if config is not None and kind not in AGENTS and not own:
        raise CliError(f"--config is for the agents of vtools run and module:Class, not {kind!r}")
    params = load_config(config) if config is not None else None
    chosen = _folds(folds, setups, name)
    ex = executor_arg(executor)
    record: dict = {"agent": kind, "config": None, "seed": seed, "runs": None}
    try:
        if kind == "random":
            from .baselines import STEP

            result = random_baseline(setups, name, people_levels=levels, people=humans, executor=ex, folds=chosen,
                                     progress=lambda n, p: stderr.print(f"{n}: p = {p:.4f}"))  # fmt: skip
            record.update(config={"grid_step": STEP}, seed=None)
        elif kind == "people":
            result = people_result(setups, name, humans, folds=chosen)
            record.update(seed=None)
        else:
            if kind == "ranking":
                log = ranking_log(setups, name, per_tool=per_tool, seed=seed, people_levels=levels, executor=ex,
                                  folds=chosen, progress=lambda n: stderr.print(f"{n}: simulated"))  # fmt: skip
                record.update(config={"per_tool": per_tool, "max_attempts": 100})
            elif kind == "sb3":
                from .sb3_agent import sb3_log

                log = sb3_log(setups, name, per_tool=per_tool, seed=seed, steps=steps, people_levels=levels,
                              executor=ex, folds=chosen, progress=stderr.print)  # fmt: skip
                record.update(config=log.attrs["config"])
            elif kind == "dqn":
                from .candidate_dqn import dqn_log

                log = dqn_log(setups, name, per_tool=per_tool, seed=seed, people_levels=levels, executor=ex,
                              folds=chosen, progress=stderr.print)  # fmt: skip
                record.update(config=log.attrs["config"])
            elif own:
                from .protocol import Evaluation
                from .submission import load_agent, play

                agent = load_agent(kind, params)
                ev = Evaluation(name, out, levels_dir=levels, runs=runs, seed=seed, setups=setups, folds=chosen)
                play(agent, ev, progress=stderr.print)
                log = None
                record.update(config=params or {}, runs=runs)
            else:
                log = agent_log(kind, setups, name, runs=runs, seed=seed, config=params, people_levels=levels,
                                executor=ex, folds=chosen)  # fmt: skip
                record.update(config=resolved(make_agent(kind, params)), runs=runs)
            if log is not None:
                log.to_csv(out, index=False)
            result = _score(out, setups, name, levels=levels, humans=humans, executor=executor,
                            partial=chosen is not None)  # fmt: skip
            if log is not None:
                result.notes += log.attrs.get("notes", [])
    finally:
        close_shared()
    typer.echo(result.table())
    for note in result.notes:
        typer.echo(note, err=True)
    _write_json(result, json_out, row=kind, command=_command(ctx), torch=kind in ("sb3", "dqn"),
                paths={"$H": humans, "$L": levels}, **record)  # fmt: skip


def register(app: typer.Typer) -> None:
    app.command("evaluate")(evaluate)
    app.command("compare")(compare_cmd)
    app.command("baseline")(baseline)
