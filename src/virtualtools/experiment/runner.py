"""Sweeps: an agent played many times on many levels, written in the published run-file format.

Each run -- one (level, run index) -- is an independent job with its own seed, derived from the
sweep's seed, the level's name and the index (``agents.base.run_seed``), so a run's rows do not
depend on the executor or on which runs were done before. Results come back in job order and
each run's rows are appended in one ``write`` and fsynced, so the file always ends in whole
runs, except perhaps a partial run cut by a kill; ``resume`` drops that partial run and skips
every complete one. The finished file is the same, byte for byte, however often it was resumed.

Columns: the published model files' (Trial, Idx, AttemptNum, TotalAttempts, Tool, PosX, PosY),
then SuccessPlace, Seed, Simulations (imagined simulations before that placement) and Engine.
As in the published files, a run that is not solved in ``attempts`` placements has one more
placement recorded and ``TotalAttempts`` = attempts + 1 (11); its ``SuccessPlace`` says what that
extra placement did, and it never counts as a solve.
"""

from __future__ import annotations

import csv
import io
import json
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..agents.base import MAX_ATTEMPTS, AgentError, play, run_seed
from ..agents.guessing import Guessing
from ..agents.prior import ObjectPrior
from ..agents.ssup import SSUP, VARIANTS, SSUPConfig, variant
from ..errors import LevelError, VirtualToolsError
from ..levels.grid_rate import grid
from ..levels.review import GRID_STEP, play_problems
from ..world import Level, check_many, load_level
from ..world.executors import resolve_executor
from ..world.files import LAUNCH_SWAP_DEFAULT, find_level_files, release_trial
from ..world.versions import engine_version

COLUMNS = ("Trial", "Idx", "AttemptNum", "TotalAttempts", "Tool", "PosX", "PosY")
EXTRA = ("SuccessPlace", "Seed", "Simulations", "Engine")
HEADER = ",".join(COLUMNS + EXTRA) + "\n"
# paramtune: S4's parameter tuning; dqn: S3's DQN + Updating (needs the ml extra, torch).
AGENTS = (*VARIANTS, "paramtune", "dqn", "guessing")


class SweepError(VirtualToolsError, ValueError):
    """A sweep that cannot start or resume: the message names the file and what is wrong."""


@dataclass(frozen=True)
class Job:
    agent: str
    config: dict[str, Any]
    level: Level
    trial: str
    index: int
    seed: int
    attempts: int
    # Where a run's own batches go (parameter tuning's refit): None, this process; "ray", nested
    # tasks on the cluster the run is on; an executor object, when runs are played here.
    inner: Any = None


def versions() -> dict[str, str]:
    """What made a sweep, for its record: the package, the engine, numpy and Python."""
    import platform

    import numpy

    from ..world.versions import PACKAGE_VERSION as __version__

    return {
        "virtualtools": __version__,
        "engine": engine_version(),
        "numpy": numpy.__version__,
        "python": platform.python_version(),
    }


def make_agent(name: str, config: dict[str, Any] | None = None, source: str = "config", executor: Any = None) -> Any:
    """The agent called ``name`` with ``config`` (SSUP parameters; the fitted ones where absent).
    ``executor`` runs parameter tuning's refit batches (the other agents' runs are one job each)."""
    if name == "guessing":
        if config:
            raise AgentError(f"{source}: the guessing agent takes no parameters, got {sorted(config)}")
        return Guessing()
    if name == "paramtune":
        from ..agents.paramtune import ParamTune, split_config

        return ParamTune(*split_config(dict(config or {}), source), executor=executor)
    if name == "dqn":
        from ..agents.dqn import DQNAgent  # torch is imported only here

        return DQNAgent.from_config(dict(config or {}), source)
    if name not in VARIANTS:
        raise AgentError(f"unknown agent {name!r}; use one of {list(AGENTS)}")
    # Parameters not given keep their fitted values (agents/ssup_fitted.json).
    return SSUP(variant(name, SSUPConfig.from_dict(SSUPConfig.fitted().to_dict() | dict(config or {}), source)))


def resolved(agent: Any) -> dict[str, Any]:
    """Every parameter an agent runs with (its ``to_dict``, else its config's; guessing has none)."""
    if hasattr(agent, "to_dict"):
        return agent.to_dict()
    return agent.config.to_dict() if hasattr(agent, "config") else {}


def _with_later_defaults(old: dict[str, Any], meta: dict[str, Any]) -> dict[str, Any]:
    """An older sweep's record with the SSUP parameters added since then, at the defaults
    that reproduce the code it ran with (so that sweep still resumes; any other value differs)."""
    if not isinstance(old, dict) or not isinstance(old.get("resolved"), dict) or not old["resolved"]:
        return old
    defaults = SSUPConfig().to_dict()
    later = {k: defaults[k] for k in meta["resolved"] if k not in old["resolved"] and k in defaults}
    return old | {"resolved": old["resolved"] | later}


def load_config(path: str | Path) -> dict[str, Any]:
    """A parameter file: JSON or TOML, a flat table of SSUP parameters."""
    p = Path(path)
    try:
        text = p.read_text()
    except OSError as e:
        raise SweepError(f"{p}: cannot read the configuration: {e.strerror}") from None
    try:
        if p.suffix == ".toml":
            try:
                import tomllib
            except ImportError:  # Python 3.10
                raise SweepError(f"{p}: TOML needs Python 3.11 or later; write the parameters as JSON") from None
            d = tomllib.loads(text)
        else:
            d = json.loads(text)
    except ValueError as e:  # TOMLDecodeError and JSONDecodeError are ValueErrors
        raise SweepError(f"{p}: not valid {'TOML' if p.suffix == '.toml' else 'JSON'}: {e}") from None
    if not isinstance(d, dict):
        raise SweepError(f"{p}: expected a table of parameters, got {type(d).__name__}")
    return d


def load_levels(paths: Sequence[str | Path], *, launch_swap: bool = LAUNCH_SWAP_DEFAULT) -> list[tuple[str, Level]]:
    """(Trial name, level) for each level file in ``paths`` (files or folders, the project's one
    search: ``world.files``), sorted by trial. ``launch_swap``: name Launch_B.json's runs
    Launch_A and vice versa, as the published data do (ENGINE-FIDELITY §3.2)."""
    try:
        by_stem = find_level_files(paths)
    except LevelError as e:
        raise SweepError(str(e)) from None
    if not by_stem:
        raise SweepError(f"no level files (*.json) in {', '.join(map(str, paths))}")
    # One trial per file: the swap renames, it never duplicates (a lone Launch_A.json is Launch_B).
    trials = {release_trial(stem, launch_swap): f for stem, f in by_stem.items()}
    return [(trial, load_level(f)) for trial, f in sorted(trials.items())]


def check_playable(agent: str, trial: str, level: Level) -> None:
    """Refuse, before the sweep starts, a level the agent cannot play."""
    if agent == "paramtune" or (agent in VARIANTS and VARIANTS[agent].get("prior") != "uniform"):
        ObjectPrior(level, 1.0, 1.0)  # raises when there is no dynamic object
    if agent == "dqn" and len(level.tool_order) != 3:
        raise AgentError(f"level {trial!r} has {len(level.tool_order)} tools; the DQN's tool head has 3")
    pts = grid(GRID_STEP, GRID_STEP // 2)
    fits = {tool: any(c.legal for c in check_many(level, [(tool, p) for p in pts])) for tool in level.tool_order}
    problems = play_problems(level, fits, GRID_STEP)
    if problems:
        # vtools check reports the same findings, in the same words (levels/review.py).
        raise SweepError(f"level {trial!r} cannot be played: " + "; ".join(p.message for p in problems))


def run_job(job: Job) -> str:
    """One run, as the CSV text of its rows (in whichever process runs it)."""
    agent = make_agent(job.agent, job.config, executor=job.inner)
    attempts = play(agent, job.level, job.seed, max_attempts=job.attempts + 1)
    solved = next((k for k, a in enumerate(attempts[: job.attempts], 1) if a.success), None)
    total = solved if solved is not None else job.attempts + 1
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    version = engine_version()
    for k, a in enumerate(attempts):
        x, y = a.position
        w.writerow(
            [job.trial, job.index, k, total, a.tool, repr(x), repr(y), a.success, job.seed, a.simulations, version]
        )
    return buf.getvalue()


def _complete_prefix(path: Path, attempts: int) -> tuple[int, set[tuple[str, int]]]:
    """Byte length of the file's whole runs, and those runs; a partial last run is not counted."""
    data = path.read_bytes()
    if not data.startswith(HEADER.encode()):
        raise SweepError(f"{path}: not a run file of this version (its header is not {HEADER.strip()!r})")
    pos = good = len(HEADER)
    done: set[tuple[str, int]] = set()
    group: list[list[str]] = []
    while pos < len(data):
        end = data.find(b"\n", pos)
        if end < 0:
            break  # a line cut by the kill
        row = next(csv.reader([data[pos:end].decode()]))
        pos = end + 1
        key = (row[0], int(row[1])) if len(row) == len(COLUMNS) + len(EXTRA) else None
        if key is None or int(row[2]) != len(group) or (group and (group[0][0], int(group[0][1])) != key):
            raise SweepError(f"{path}: malformed or interleaved rows at byte {pos}; not resumable")
        group.append(row)
        if len(group) == int(row[3]) or (len(group) == attempts + 1):
            done.add(key)
            good, group = pos, []
    return good, done


def run_sweep(
    agent: str,
    levels: Sequence[tuple[str, Level]],
    runs: int,
    out: str | Path,
    *,
    config: dict[str, Any] | None = None,
    seed: int = 0,
    attempts: int = MAX_ATTEMPTS,
    executor: Any = None,
    resume: bool = False,
    progress: Callable[[int, int], None] | None = None,
    inner: Any = None,
) -> int:
    """Play ``runs`` runs of ``agent`` on each level and append them to ``out``; returns how
    many runs were played now. ``progress(done, total)`` is called after each run.

    ``inner``: where the batches inside a run go (parameter tuning's refit, 5 chains x 20
    simulations per MH iteration): ``"ray"`` for nested tasks when ``executor`` is Ray, or an
    executor for runs played in this process (``executor`` serial). The file does not change."""
    out = Path(out)
    make_agent(agent, config)  # a bad name or parameter fails here, not in a worker
    for trial, level in levels:
        check_playable(agent, trial, level)
    meta = {
        "agent": agent,
        "config": dict(config or {}),
        "resolved": resolved(make_agent(agent, config)) if agent != "guessing" else {},
        "seed": int(seed),
        "attempts": int(attempts),
        "engine": engine_version(),
        "levels": {t: lv.content_hash() for t, lv in levels},
    }
    side = out.with_name(out.name + ".meta.json")
    done: set[tuple[str, int]] = set()
    if out.exists() and out.stat().st_size:
        if not resume:
            raise SweepError(f"{out} exists; pass --resume to continue it, or choose another file")
        old = _with_later_defaults(json.loads(side.read_text()), meta) if side.exists() else None
        # The versions are a record, not a condition: runs do not depend on them (docs/agents.md,
        # "Portable runs"), so a sweep resumes under a newer numpy or Python.
        old_plan = {k: v for k, v in old.items() if k != "versions"} if isinstance(old, dict) else old
        if old_plan != meta:
            diff = sorted(k for k in meta if old_plan is None or old_plan.get(k) != meta[k])
            raise SweepError(f"{out}: cannot resume a different sweep (differs in {diff}; see {side.name})")
        good, done = _complete_prefix(out, attempts)
        with open(out, "r+b") as f:
            f.truncate(good)
    else:
        side.write_text(json.dumps(meta | {"versions": versions()}, indent=1) + "\n")
        with open(out, "wb") as f:
            f.write(HEADER.encode())
            f.flush()
            os.fsync(f.fileno())
    # Run i of every level before run i + 1 of any: a sweep stopped early still scores every level.
    jobs = [
        Job(agent, dict(config or {}), level, trial, i, run_seed(seed, trial, i), attempts, inner)
        for i in range(runs)
        for trial, level in levels
        if (trial, i) not in done
    ]
    total, finished = len(levels) * runs, len(levels) * runs - len(jobs)
    if progress:
        progress(finished, total)
    fd = os.open(out, os.O_WRONLY | os.O_APPEND)
    try:
        for text in resolve_executor(executor).map(run_job, jobs):
            os.write(fd, text.encode())  # one write per run: whole runs, or a cut last one
            os.fsync(fd)
            finished += 1
            if progress:
                progress(finished, total)
    finally:
        os.close(fd)
    return len(jobs)
