"""``vtools fit --ablations``: does each of SSUP's components still matter at the fitted optimum?

The paper's ablations (§3.2: Prior + Simulator, Prior + Updating, Simulator + Updating) use the
full model's parameters with one component switched off, and each fits people worse (Table 1).
A joint fit can move the shared parameters to where a component no longer matters (one imagined
simulation per proposal and a small learning rate make updating irrelevant: docs/fitting.md
item 11), so the fitted optimum is checked the same way. Each ablation plays the candidate's
configuration with its switch (``agents/ssup.py`` ``VARIANTS``) at the search's highest fidelity,
with the search's seeds (common random numbers); the full model's runs are the candidate's own.
All are scored together against people (one comparison, so one bootstrap) by total ABCS with
95 % CIs, and the paired tests over levels of per-level ABCS (analysis/paired.py) are given
beside them. An ablation is *separated* when its CI lies wholly above the full model's.

``among = N > 1`` makes the paper's result a constraint on the choice (``--ablations-among``):
the best N candidates at the highest fidelity are examined in order of total ABCS, and the first
whose three ablations are all separated is chosen. For the candidates passed over, the ablations
stop at the first that is not separated (the rest would not change the verdict). The
unconstrained optimum stays in the record beside the choice (``fitted.json`` ``ablations``), so
a reader sees what the constraint costs. Run files go to ``ablations/tNNNN/`` (one folder per
candidate examined) and resume; ``ablations.csv`` is the table, one row per ablation played.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import pandas as pd

from .fit import Candidate, FitError, FitResult, Search
from .runner import make_agent, resolved, run_sweep

ABLATIONS = ("prior_sim", "prior_update", "sim_update")


@dataclass(frozen=True)
class AblationCheck:
    """One ablation against the full model at one candidate (the module docstring)."""

    candidate: int
    ablation: str
    runs: int
    total_abcs: float
    ci: tuple[float, float]
    full_abcs: float
    full_ci: tuple[float, float]
    paired_t_p: float
    wilcoxon_p: float

    @property
    def separated(self) -> bool:
        """The ablation's CI lies wholly above (worse than) the full model's."""
        return self.ci[0] > self.full_ci[1]


@dataclass
class AblationChoice:
    """The candidates examined, in order, with their checks; ``chosen`` is the first whose
    ablations are all separated (None when none of them is)."""

    examined: list[Candidate]
    checks: dict[int, list[AblationCheck]] = field(default_factory=dict)
    chosen: Candidate | None = None

    @property
    def all_checks(self) -> list[AblationCheck]:
        return [c for cand in self.examined for c in self.checks[cand.number]]


def check_candidate(
    search: Search,
    candidate: Candidate,
    *,
    stop_at_overlap: bool = False,
    replicates: int = 1000,
    progress: Callable[[str, int, int], None] | None = None,
) -> list[AblationCheck]:
    """Play and score the ablations at ``candidate``'s configuration, in :data:`ABLATIONS`'
    order; with ``stop_at_overlap``, stop after the first one that is not separated."""
    from ..analysis.loading import read_runs
    from ..analysis.metrics import compare
    from ..analysis.paired import model_pairs

    runs = search.fidelities[-1]
    folder = search.out / "ablations" / f"t{candidate.number:04d}"
    folder.mkdir(parents=True, exist_ok=True)
    config = search.config(candidate.params)
    datasets = [read_runs(search.trial_file(candidate.number), name=search.agent, first=runs)]
    levels = [t for t, _ in search.levels]
    checks: list[AblationCheck] = []
    for name in ABLATIONS:
        path = folder / f"{name}.csv"
        run_sweep(name, search.levels, runs, path, config=config, seed=search.seed, attempts=search.attempts,
                  executor=search.executor, resume=True,
                  progress=(lambda d, t, n=name: progress(n, d, t)) if progress else None)  # fmt: skip
        datasets.append(read_runs(path, name=name))
        # All played so far are scored together, so the final verdict is one comparison's.
        comparison = compare(search.people, datasets, replicates=replicates, levels=levels)
        pairs = {p.b: p for p in model_pairs(comparison) if p.metric == "abcs"}
        full = comparison.models[0]
        checks = [
            AblationCheck(
                candidate=candidate.number,
                ablation=m.name,
                runs=runs,
                total_abcs=m.total_abcs,
                ci=tuple(m.ci["total_abcs"]),
                full_abcs=full.total_abcs,
                full_ci=tuple(full.ci["total_abcs"]),
                paired_t_p=pairs[m.name].t_p,
                wilcoxon_p=pairs[m.name].wilcoxon_p,
            )  # fmt: skip
            for m in comparison.models[1:]
        ]
        if stop_at_overlap and not all(c.separated for c in checks):
            break
    return checks


def check_ablations(
    search: Search,
    result: FitResult,
    *,
    among: int = 1,
    replicates: int = 1000,
    progress: Callable[[str, int, int], None] | None = None,
) -> AblationChoice:
    """The ablations at the optimum (``among = 1``: all three, whatever they show), or the best
    of the ``among`` best candidates whose ablations are all separated (the module docstring).
    Writes ``ablations/`` and ``ablations.csv``. ``progress(label, done, total)``."""
    if search.agent != "ssup":
        raise FitError(f"--ablations checks the full SSUP's components; the search fits {search.agent}")
    if replicates < 1:
        raise FitError(f"the ablations' CIs need >= 1 bootstrap replicate, got {replicates}")
    if among < 1:
        raise FitError(f"the ablations are checked at >= 1 candidate, got {among}")
    complete = [c for c in result.candidates if c.state == "complete" and c.duplicate_of is None]
    ranked = sorted(complete, key=lambda c: (c.value, c.number))[:among]
    choice = AblationChoice(examined=[])
    for cand in ranked:
        choice.examined.append(cand)
        label = (lambda n, d, t, c=cand.number: progress(f"t{c:04d} {n}", d, t)) if progress else None
        checks = check_candidate(search, cand, stop_at_overlap=among > 1, replicates=replicates, progress=label)
        choice.checks[cand.number] = checks
        if len(checks) == len(ABLATIONS) and all(c.separated for c in checks):
            choice.chosen = cand
            break
    rows = [
        {
            "candidate": c.candidate,
            "chosen": choice.chosen is not None and c.candidate == choice.chosen.number,
            "ablation": c.ablation,
            "runs": c.runs,
            "total_abcs": c.total_abcs,
            "ci_low": c.ci[0],
            "ci_high": c.ci[1],
            "full_total_abcs": c.full_abcs,
            "full_ci_low": c.full_ci[0],
            "full_ci_high": c.full_ci[1],
            "separated": c.separated,
            "paired_t_p": c.paired_t_p,
            "wilcoxon_p": c.wilcoxon_p,
        }  # fmt: skip
        for c in choice.all_checks
    ]
    pd.DataFrame(rows).to_csv(search.out / "ablations.csv", index=False)
    return choice


def constrained_result(search: Search, result: FitResult, choice: AblationChoice) -> FitResult:
    """``result`` with the candidate the ablations chose as its choice (itself when they chose
    the optimum or nothing)."""
    if choice.chosen is None or choice.chosen.number == result.best.number:
        return result
    config = resolved(make_agent(search.agent, search.config(choice.chosen.params)))
    return FitResult(result.out, result.candidates, choice.chosen, config)


def ablation_record(result: FitResult, choice: AblationChoice, among: int) -> dict:
    """What ``fitted.json`` says of the ablation check: the rule, the candidates examined and
    the unconstrained optimum beside the choice."""
    return {
        "rule": (
            "the three ablations at the optimum, at the highest fidelity"
            if among == 1
            else f"the best of the {among} best candidates whose three ablations all fit people worse, CIs apart"
        ),
        "examined": [c.number for c in choice.examined],
        "separated": {
            str(n): all(c.separated for c in cs) and len(cs) == len(ABLATIONS) for n, cs in choice.checks.items()
        },
        "chosen": choice.chosen.number if choice.chosen is not None else None,
        "unconstrained_best": {"trial": result.best.number, "total_abcs": result.best.value, "runs": result.best.runs},
    }
