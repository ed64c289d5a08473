"""``vtools reproduce``: every model of the paper's Table 1 on the paper's levels, then the report.

The seven rows: SSUP, its three ablations, parameter tuning, DQN + Updating and guessing. A
*tier* is a declarative plan (:class:`Plan`): runs per level of each model, the DQN's training
(instances, levels per template, checkpoints) and the guessing grid. ``quick`` is sized from
measured per-run costs to finish within an hour on a quiet 2-core machine (docs/reproduce.md
gives the arithmetic); ``paper`` is the paper's size, 250 runs each and 150,000 training
instances, a cluster job.

Everything goes under one folder, one file per model, so a stopped reproduction resumes model
by model (``resume``): the sweeps through the runner's own resume (a run file is the same
however often it was resumed), the DQN's training from its last checkpoint, the guessing grid
skipped once written. Because the runner plays run i of every level before run i + 1, a tier
with more runs continues a smaller one's files (its first runs are the smaller tier's).

    OUT/runs/<model>.csv (+ .meta.json)   the run files, the published model-file format
    OUT/runs/guessing_stats.csv           the exact guessing rates (published format)
    OUT/dqn/model.pt (+ .stepN.pt, .log.csv, .val.csv, .png)   the DQN's training (Fig. 9A)
    OUT/report/                           vtools report on these files (Table 1 beside the paper's)
    OUT/reproduce.json, OUT/REPRODUCE.md  the plan, each stage's wall time, the section 5 checks
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from ..world import Level
from ..world.executors import resolve_executor
from .reproduce_plan import (  # noqa: F401 (the plans are part of this module's face)
    LABELS,
    MODELS,
    PUBLISHED,
    SWEPT,
    TIERS,
    DQNTraining,
    Outcome,
    Plan,
    Progress,
    ReproduceError,
    make_plan,
    published_files,
    run_file,
)
from .reproduce_stages import guessing_stage, report_stage, sweep_stage, train_stage
from .reproduce_summary import write_summary
from .runner import load_levels, versions


def _check_humans(humans: str | Path) -> Path:
    p = Path(humans)
    if not p.is_file():
        raise ReproduceError(f"--humans {p}: no such file (people's placements, FullGameSuccessData.csv)")
    return p


def reproduce(
    levels: Sequence[str | Path],
    humans: str | Path,
    out: str | Path,
    plan: Plan,
    *,
    executor: Any = None,
    resume: bool = False,
    published: str | Path | None = None,
    progress: Progress | None = None,
    command: str = "",
) -> Outcome:
    """Play every model of ``plan`` on ``levels``, score them against ``humans`` and write the
    report (module docstring for the layout). ``executor`` plays the runs (serial, pool, an
    int, ray or an executor object); a run's file is the same on every executor."""
    humans = _check_humans(humans)
    extra = published_files(published, plan.models) if published is not None else {}
    out = Path(out)
    lv: list[tuple[str, Level]] = load_levels(levels)
    (out / "runs").mkdir(parents=True, exist_ok=True)
    record = out / "reproduce.json"
    old = json.loads(record.read_text()) if record.exists() else {}
    if old and not resume:
        raise ReproduceError(f"{out} holds a reproduction ({record.name}); pass --resume to continue it")
    ex = resolve_executor(executor)
    result = Outcome(out, {}, seconds=dict(old.get("seconds", {})))
    result.executor = {"kind": type(ex).__name__, "workers": int(getattr(ex, "workers", 1))}
    say = progress or (lambda stage, done, total: None)

    def timed(stage: str, fn: Callable[[], Any], fresh: bool = False) -> Any:
        t0 = time.monotonic()
        value = fn()
        # A resumed stage adds its time to what the earlier sessions spent on it; a stage whose
        # file was removed to be played again (``fresh``) starts its count afresh.
        before = 0.0 if fresh else result.seconds.get(stage, 0.0)
        result.seconds[stage] = round(before + time.monotonic() - t0, 1)
        _write_record(record, plan, result, command)
        return value

    _write_record(record, plan, result, command)
    for model in plan.models:
        if model == "guessing":
            result.files["guessing"] = timed("guessing", lambda: guessing_stage(lv, out, plan, ex, resume, say))
            if plan.guessing_runs:
                path, k = run_file(out, "guessing"), plan.guessing_runs
                played = timed(
                    "guessing_runs",
                    lambda p=path, k=k: sweep_stage("guessing", lv, k, p, plan, ex, resume, say),
                    fresh=not path.exists(),
                )
                result.files["guessing_runs"], result.played["guessing_runs"] = path, played
            continue
        config = None
        if model == "dqn":
            config = {"model": timed("dqn_training", lambda: train_stage(out, plan, ex, resume, say))}
        path = run_file(out, model)

        def sweep(m: str = model, c: dict | None = config, p: Path = path) -> int:
            return sweep_stage(m, lv, plan.runs[m], p, plan, ex, resume, say, c)

        result.files[model], result.played[model] = path, timed(model, sweep, fresh=not path.exists())
    result.report = timed("report", lambda: report_stage(humans, result.files, extra, levels, out, plan, say))
    write_summary(result, plan, command)
    return result


def _write_record(path: Path, plan: Plan, result: Outcome, command: str) -> None:
    data = {
        "command": command,
        "plan": plan.to_dict(),
        "executor": result.executor,
        "seconds": result.seconds,
        "versions": versions(),
    }
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(data, indent=1) + "\n")
    os.replace(tmp, path)
