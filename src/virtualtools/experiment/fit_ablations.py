"""``vtools fit --ablations``: does each of SSUP's components still matter at the fitted optimum?

The paper's ablations (§3.2: Prior + Simulator, Prior + Updating, Simulator + Updating) use the
full model's parameters with one component switched off, and each fits people worse (Table 1).
A joint fit can move the shared parameters to where a component no longer matters (one imagined
simulation per proposal and a small learning rate make updating irrelevant: docs/fitting.md
item 11), so the fitted optimum is checked the same way. Each ablation plays the chosen
configuration with its switch (``agents/ssup.py`` ``VARIANTS``) at the search's highest fidelity,
with the search's seeds (common random numbers); the full model's runs are the chosen
candidate's own. All are scored together against people (one comparison, so one bootstrap) by
total ABCS with 95 % CIs, and the paired tests over levels of per-level ABCS (analysis/paired.py)
are given beside them. An ablation is *separated* when its CI lies wholly above the full
model's. Run files go to ``ablations/`` and resume; ``ablations.csv`` is the table.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import pandas as pd

from .fit import FitError, FitResult, Search
from .runner import run_sweep

ABLATIONS = ("prior_sim", "prior_update", "sim_update")


@dataclass(frozen=True)
class AblationCheck:
    """One ablation against the full model at the optimum (the module docstring)."""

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


def check_ablations(
    search: Search,
    result: FitResult,
    *,
    replicates: int = 1000,
    progress: Callable[[str, int, int], None] | None = None,
) -> list[AblationCheck]:
    """Play and score the three ablations at ``result``'s chosen configuration (the module
    docstring); writes ``ablations/`` and ``ablations.csv``. ``progress(ablation, done, total)``."""
    from ..analysis.loading import read_runs
    from ..analysis.metrics import compare
    from ..analysis.paired import model_pairs

    if search.agent != "ssup":
        raise FitError(f"--ablations checks the full SSUP's components; the search fits {search.agent}")
    if replicates < 1:
        raise FitError(f"the ablations' CIs need >= 1 bootstrap replicate, got {replicates}")
    best, runs = result.best, search.fidelities[-1]
    folder = search.out / "ablations"
    folder.mkdir(parents=True, exist_ok=True)
    config = search.config(best.params)
    files = {}
    for name in ABLATIONS:
        files[name] = folder / f"{name}.csv"
        run_sweep(name, search.levels, runs, files[name], config=config, seed=search.seed, attempts=search.attempts,
                  executor=search.executor, resume=True,
                  progress=(lambda d, t, n=name: progress(n, d, t)) if progress else None)  # fmt: skip
    full = read_runs(search.trial_file(best.number), name=search.agent, first=runs)
    datasets = [full] + [read_runs(files[n], name=n) for n in ABLATIONS]
    levels = [t for t, _ in search.levels]
    comparison = compare(search.people, datasets, replicates=replicates, levels=levels)
    pairs = {p.b: p for p in model_pairs(comparison) if p.metric == "abcs"}
    first = comparison.models[0]
    checks = [
        AblationCheck(
            ablation=m.name,
            runs=runs,
            total_abcs=m.total_abcs,
            ci=tuple(m.ci["total_abcs"]),
            full_abcs=first.total_abcs,
            full_ci=tuple(first.ci["total_abcs"]),
            paired_t_p=pairs[m.name].t_p,
            wilcoxon_p=pairs[m.name].wilcoxon_p,
        )  # fmt: skip
        for m in comparison.models[1:]
    ]
    rows = [
        {
            "ablation": c.ablation,
            "candidate": best.number,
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
        for c in checks
    ]
    pd.DataFrame(rows).to_csv(search.out / "ablations.csv", index=False)
    return checks
