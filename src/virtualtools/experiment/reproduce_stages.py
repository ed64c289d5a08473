"""The stages of ``vtools reproduce`` (experiment/reproduce.py): a model's sweep, the DQN's
training, the exact guessing rates and the report. Each resumes from what is on disk."""

from __future__ import annotations

import json
import os
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

from ..world import Level
from ..world.executors import RayExecutor, Serial, resolve_executor
from ..world.versions import engine_version
from .reproduce_plan import MODELS, Plan, ReproduceError
from .runner import run_sweep

Say = Callable[[str, int, int], None]


def sweep_stage(
    model: str,
    levels: Sequence[tuple[str, Level]],
    runs: int,
    path: Path,
    plan: Plan,
    ex: Any,
    resume: bool,
    say: Say,
    config: dict[str, Any] | None = None,
) -> int:
    """``model``'s runs into ``path`` (the runner's resume); returns the runs played now."""
    executor, inner = ex, None
    if model == "paramtune":
        if isinstance(ex, RayExecutor):
            inner = "ray"  # each run's refits fan out as nested tasks over the cluster
        elif ex.workers > 1 and runs * len(levels) < ex.workers:
            executor, inner = Serial(), ex  # fewer runs than workers: batch the refits instead
    elif model == "dqn" and isinstance(ex, RayExecutor):
        # Torch picks its CPU kernels by the CPU, so a DQN run may differ in the last bit on
        # another node's CPU (docs/agents.md, "Portable runs"): its runs, cheap, stay here.
        executor = resolve_executor("pool")
    return run_sweep(
        model,
        levels,
        runs,
        path,
        config=config,
        seed=plan.seed,
        executor=executor,
        resume=resume,
        progress=lambda done, total: say(model, done, total),
        inner=inner,
    )


def _generate(job: tuple[str, int]) -> Level:
    """One generated training or validation level (in whichever process runs it)."""
    from ..envs.levels import generated

    return generated(*job)


def _relative(path: Path) -> str:
    """``path`` relative to the working directory where it is under it: a sweep's record then
    names no machine's folders."""
    try:
        return Path(os.path.relpath(path.resolve(), Path.cwd())).as_posix()
    except ValueError:  # another drive (Windows)
        return str(path)


def _plan_record(plan: Plan) -> dict[str, Any]:
    return json.loads(json.dumps(asdict(plan.dqn)))


def _checkpoints(folder: Path) -> list[tuple[int, Path]]:
    found = []
    for p in folder.glob("model.step*.pt"):
        m = re.fullmatch(r"model\.step(\d+)\.pt", p.name)
        if m:
            found.append((int(m.group(1)), p))
    return sorted(found)


def train_stage(out: Path, plan: Plan, ex: Any, resume: bool, say: Say) -> str:
    """The DQN of DQN + Updating trained as ``plan.dqn`` says, into ``OUT/dqn/model.pt``; a
    stopped training continues from its last checkpoint. Returns the model's path for the
    agent's configuration."""
    from ..agents.dqn import load_checkpoint
    from ..agents.dqn_figures import plot_training
    from ..agents.dqn_train import TrainConfig, train

    d = out / "dqn"
    d.mkdir(parents=True, exist_ok=True)
    model, want = d / "model.pt", _plan_record(plan)

    def check(path: Path) -> dict[str, Any]:
        info = load_checkpoint(path)[1]
        if info.get("reproduce") != want:
            raise ReproduceError(
                f"{path}: trained with another plan ({info.get('reproduce')}); this one is {want}. "
                "Use another --out, or remove the dqn folder to train again"
            )
        return info

    if model.exists():
        check(model)
        say("dqn training", plan.dqn.steps, plan.dqn.steps)
        return _relative(model)
    init = None
    steps = _checkpoints(d)
    if steps:
        if not resume:
            raise ReproduceError(f"{d} holds a stopped training ({steps[-1][1].name}); pass --resume to continue it")
        init = steps[-1][1]
        check(init)
    t = plan.dqn
    jobs = [(tpl, s) for tpl in t.templates for s in range(t.train_levels)]
    jobs += [(tpl, s) for tpl in t.templates for s in range(t.val_start, t.val_start + t.val_levels)]
    generated = []
    say("dqn levels", 0, len(jobs))
    # Generating is deterministic and cached on disk: the executor's workers share it out.
    for lv in resolve_executor(ex).map(_generate, jobs):
        generated.append(lv)
        say("dqn levels", len(generated), len(jobs))
    n_train = len(t.templates) * t.train_levels
    cfg = TrainConfig(
        steps=t.steps,
        eps_steps=max(1, 2 * t.steps // 3),  # vtools train-dqn's default schedule
        epoch=min(t.epoch, t.steps),
        checkpoint_every=t.checkpoint_every,
        seed=t.seed,
    )
    info = {"label": f"vtools reproduce --tier {plan.tier}: {t.steps} instances", "reproduce": want}
    res = train(
        generated[:n_train],
        generated[n_train:],
        cfg,
        model,
        info=info,
        init=init,
        progress=lambda step, rec: say("dqn training", step, t.steps),
    )
    plot_training(res["log"], res["val"], d / "model.png")  # Fig. 9A (reward) and 9B (validation)
    return _relative(model)


def guessing_stage(levels: Sequence[tuple[str, Level]], out: Path, plan: Plan, ex: Any, resume: bool, say: Say) -> Path:
    """The exact guessing rates on the ``plan.guessing_step`` grid (``vtools guessing-stats``),
    once: a written file with the same grid and levels is kept."""
    from ..agents.guessing import tool_rates, write_guessing_stats

    path = out / "runs" / "guessing_stats.csv"
    side = path.with_name(path.name + ".meta.json")
    meta = {
        "step": plan.guessing_step,
        "engine": engine_version(),
        "levels": {t: lv.content_hash() for t, lv in levels},
    }
    if path.exists() and side.exists():
        if json.loads(side.read_text()) != meta:
            raise ReproduceError(f"{path}: made on another grid or other levels (see {side.name}); use another --out")
        say("guessing", len(levels), len(levels))
        return path
    rates = {}
    say("guessing", 0, len(levels))
    for i, (trial, level) in enumerate(levels, 1):
        rates[trial] = tool_rates(level, step=plan.guessing_step, executor=ex)
        say("guessing", i, len(levels))
    write_guessing_stats(rates, path)
    side.write_text(json.dumps(meta, indent=1) + "\n")
    return path


def report_models(files: Mapping[str, Path], published: Mapping[str, Path]) -> dict[str, Path]:
    """The report's models, in Table 1's order: ours (guessing's exact rates as ``guessing``,
    its sampled runs as ``guessing_runs``), then the authors' files."""
    order = [m for m in MODELS if m in files] + [m for m in files if m not in MODELS]
    return {m: files[m] for m in order} | dict(published)


def report_stage(
    humans: Path,
    files: Mapping[str, Path],
    published: Mapping[str, Path],
    level_dirs: Sequence[str | Path],
    out: Path,
    plan: Plan,
    say: Say,
) -> Any:
    """``vtools report`` on the reproduction's files (and the authors', when given)."""
    from ..analysis.report import build_report

    say("report", 0, 1)
    report = build_report(
        humans, report_models(files, published), out / "report", level_dirs=level_dirs, replicates=plan.replicates
    )
    say("report", 1, 1)
    return report
