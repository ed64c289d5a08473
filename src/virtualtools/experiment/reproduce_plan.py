"""The plans of ``vtools reproduce`` (experiment/reproduce.py runs them): Table 1's seven models,
the tiers (declarative: runs per level of each model, the DQN's training, the guessing grid;
docs/reproduce.md gives the quick tier's arithmetic), where each model's file goes, and the
authors' published model files to put beside them."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

from ..errors import VirtualToolsError

# Table 1's rows, in the paper's order of section 5 (the report keeps this order).
MODELS = ("ssup", "prior_sim", "prior_update", "sim_update", "paramtune", "dqn", "guessing")
LABELS = {
    "ssup": "SSUP",
    "prior_sim": "Prior + Simulator",
    "prior_update": "Prior + Updating",
    "sim_update": "Simulator + Updating",
    "paramtune": "Parameter tuning",
    "dqn": "DQN + Updating",
    "guessing": "Guessing",
}
# The authors' model files (tool-games/data/original_levels/models), by our model names.
PUBLISHED = {
    "ssup": "ssup_full",
    "prior_sim": "ablations_pri_phys",
    "prior_update": "ablations_pri_mem",
    "sim_update": "ablations_phys_mem",
    "paramtune": "altmod_param_learn",
    "dqn": "altmod_dqn",
    "guessing": "guessing_stats",
}
SWEPT = tuple(m for m in MODELS if m != "guessing")  # models played by the runner


class ReproduceError(VirtualToolsError, ValueError):
    """A reproduction that cannot start or resume: the message says what and where."""


@dataclass(frozen=True)
class DQNTraining:
    """How the DQN of DQN + Updating is trained (S3.1; ``vtools train-dqn``'s options)."""

    steps: int
    train_levels: int  # per template: seeds 0 .. train_levels - 1
    val_levels: int  # per template: seeds val_start ..
    val_start: int = 900
    templates: tuple[str, ...] = ("Basic", "Catapult", "Shafts", "Table", "Towers")
    checkpoint_every: int = 10_000
    epoch: int = 1000
    seed: int = 0


@dataclass(frozen=True)
class Plan:
    """A tier: what ``vtools reproduce`` plays. ``runs`` holds runs per level for each played
    model; ``guessing_runs`` sampled guessing runs per level beside the exact rates (0: none)."""

    tier: str
    runs: Mapping[str, int]
    dqn: DQNTraining
    guessing_step: int = 10
    guessing_runs: int = 0
    models: tuple[str, ...] = MODELS
    seed: int = 0
    replicates: int = 1000

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["runs"] = dict(self.runs)
        return d


TIERS: dict[str, Plan] = {
    # Sized from per-run costs measured on this 2-core machine, scaled to its quiet speed
    # (docs/reproduce.md, "The quick tier"): about 45 minutes of a 60-minute budget, most of
    # it parameter tuning (a refit after every failed placement, 2,100 simulations each).
    "quick": Plan(
        tier="quick",
        runs={"ssup": 10, "prior_sim": 10, "prior_update": 10, "sim_update": 10, "paramtune": 2, "dqn": 10},
        dqn=DQNTraining(steps=6000, train_levels=20, val_levels=4, checkpoint_every=2000, epoch=250),
        guessing_step=20,
        guessing_runs=10,
    ),
    # The paper: 250 runs per level and model (§4), the DQN trained for 150,000 instances on
    # 900 levels of each of its five templates, validated on 100 (§5.2, S3).
    "paper": Plan(
        tier="paper",
        runs=dict.fromkeys(SWEPT, 250),
        dqn=DQNTraining(steps=150_000, train_levels=900, val_levels=100),
        guessing_step=10,
        guessing_runs=250,
    ),
}


def make_plan(
    tier: str,
    *,
    runs: int | None = None,
    models: Sequence[str] | None = None,
    dqn_steps: int | None = None,
    dqn_levels: int | None = None,
    dqn_templates: Sequence[str] | None = None,
    guessing_step: int | None = None,
    replicates: int | None = None,
) -> Plan:
    """The tier's plan with the given overrides: ``runs`` for every played model, ``models`` a
    subset of :data:`MODELS`, ``dqn_steps`` training instances, ``dqn_levels`` training levels
    per template (validation: a fifth of it, at least 1), ``dqn_templates`` the generators."""
    if tier not in TIERS:
        raise ReproduceError(f"unknown tier {tier!r}; use one of {sorted(TIERS)}")
    plan = TIERS[tier]
    if models is not None:
        unknown = [m for m in models if m not in MODELS]
        if unknown or not models:
            raise ReproduceError(f"unknown model(s) {unknown or models}; the models of Table 1 are {list(MODELS)}")
        plan = replace(plan, models=tuple(m for m in MODELS if m in models))
    if runs is not None:
        if runs < 1:
            raise ReproduceError(f"runs per level must be at least 1, got {runs}")
        plan = replace(plan, runs=dict.fromkeys(plan.runs, runs), guessing_runs=runs if plan.guessing_runs else 0)
    dqn = plan.dqn
    if dqn_steps is not None:
        every = min(dqn.checkpoint_every, max(1, dqn_steps // 2))
        dqn = replace(dqn, steps=dqn_steps, checkpoint_every=every, epoch=min(dqn.epoch, dqn_steps))
    if dqn_levels is not None:
        dqn = replace(dqn, train_levels=dqn_levels, val_levels=max(1, dqn_levels // 5))
    if dqn_templates is not None:
        dqn = replace(dqn, templates=tuple(dqn_templates))
    plan = replace(plan, dqn=dqn)
    if guessing_step is not None:
        plan = replace(plan, guessing_step=guessing_step)
    if replicates is not None:
        plan = replace(plan, replicates=replicates)
    return plan


@dataclass
class Outcome:
    """What a reproduction wrote: the files per model, the report, each stage's seconds."""

    out: Path
    files: dict[str, Path]
    report: Any = None
    seconds: dict[str, float] = field(default_factory=dict)
    played: dict[str, int] = field(default_factory=dict)
    executor: dict[str, Any] = field(default_factory=dict)  # its kind and workers, for the record

    @property
    def summary(self) -> Path:
        return self.out / "REPRODUCE.md"


Progress = Callable[[str, int, int], None]  # (stage, done, total)


def run_file(out: Path, model: str) -> Path:
    """Where ``model``'s run file of a reproduction in ``out`` lives."""
    return out / "runs" / f"{model}.csv"


def published_files(folder: str | Path, models: Sequence[str] = MODELS) -> dict[str, Path]:
    """The authors' model files in ``folder`` for ``models``, named for the report
    (``<file stem>_published``, which the report matches to the paper's rows)."""
    d = Path(folder)
    if not d.is_dir():
        raise ReproduceError(f"--published {d}: no such folder (the authors' model files, e.g. ssup_full.csv)")
    found = {f"{PUBLISHED[m]}_published": d / f"{PUBLISHED[m]}.csv" for m in models}
    found = {k: p for k, p in found.items() if p.is_file()}
    if not found:
        names = ", ".join(f"{PUBLISHED[m]}.csv" for m in models)
        raise ReproduceError(f"--published {d}: none of the authors' model files ({names}) is there")
    return found
