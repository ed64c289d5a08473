"""What ``vtools fit`` writes when a search ends (experiment/fit.py runs the search): the search
record, the fitted configuration, the objective's noise at each fidelity, and Fig. S2-style
sensitivity around the optimum.

**Sensitivity** (S5, Fig. S2, but around the fitted optimum rather than hand-set defaults): each
fitted parameter is varied alone over a grid of its range (the optimum among the values), the
others held at the optimum; each value plays ``runs`` runs per level with the search's seeds
(common random numbers, so the curve's shape is the parameter's effect, not the runs' luck) and
is scored by total ABCS with a bootstrap 95 % CI (participants and runs resampled within
levels). The optimum's own runs are the chosen candidate's first ``runs`` runs, copied, not
played again; every value's run file resumes, so a stopped sensitivity goes on where it was.
"""

from __future__ import annotations

import csv
import json
import math
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..analysis.figures import save, sensitivity_plot
from ..analysis.sensitivity import Sensitivity
from .fit import BOUNDS, BOUNDS_ALL, Candidate, FitResult, Search
from .runner import HEADER
from .sweeps import sensitivity_sweep, value_file


def write_outputs(search: Search, result: FitResult, *, ablations: dict[str, Any] | None = None) -> None:
    """search.csv, fitted.json and noise.json (with its plot) in the search's folder;
    ``ablations``: the ablation check's record for fitted.json (fit_ablations.ablation_record)."""
    rows = []
    for c in result.candidates:
        row = {"trial": c.number, "state": c.state, "runs": c.runs, "total_abcs": c.value, "why": c.why,
               "duplicate_of": c.duplicate_of}  # fmt: skip
        row.update({p: c.params.get(p) for p in search.params})
        for r, v in c.scores.items():
            row[f"total_abcs_{r}"] = v
            row[f"attempt_rmse_{r}"], row[f"accuracy_rmse_{r}"] = c.rmse[r]
        rows.append(row)
    pd.DataFrame(rows).to_csv(search.out / "search.csv", index=False)
    noise = objective_noise(search, result.best)
    (search.out / "noise.json").write_text(json.dumps(noise, indent=1) + "\n")
    fitted = {
        "parameters": {k: v for k, v in result.config.items() if k in BOUNDS or k in search.params},
        "fit": {
            "agent": search.agent,
            "levels": [t for t, _ in search.levels],
            "people": f"{search.humans_path.name} (sha256 {search.plan['people_sha256'][:16]}…)",
            "objective": "total ABCS (S5), attempt and accuracy RMSE beside it",
            "search": f"vtools fit: Optuna TPE over {', '.join(search.params)}; fidelities {list(search.fidelities)} "
            f"runs per level, successive halving by {search.eta}; seed {search.seed}",
            "candidates": len(result.candidates),
            "chosen": {
                "trial": result.best.number,
                "total_abcs": result.best.value,
                "runs": result.best.runs,
                "bootstrap_sd": noise[str(result.best.runs)]["sd"],
            },  # fmt: skip
        },
    }
    if ablations is not None:
        fitted["fit"]["ablations"] = ablations
    (search.out / "fitted.json").write_text(json.dumps(fitted, indent=1) + "\n")
    plot_search(search, result, noise)


def objective_noise(search: Search, best: Candidate, replicates: int = 1000) -> dict[str, dict[str, float]]:
    """The objective's noise at each fidelity the chosen candidate reached: the bootstrap sd and
    95 % CI of its total ABCS (resampling runs within levels)."""
    out = {}
    path = search.trial_file(best.number)
    for runs in sorted(best.scores):
        row = search.score(path, runs, replicates=replicates)
        reps = row.ci.get("total_abcs", (math.nan, math.nan))
        out[str(runs)] = {"total_abcs": row.total_abcs, "sd": _bootstrap_sd(search, path, runs, replicates),
                          "ci_low": reps[0], "ci_high": reps[1]}  # fmt: skip
    return out


def _bootstrap_sd(search: Search, path: Path, runs: int, replicates: int) -> float:
    """The sd of total ABCS over bootstrap replicates of the model's runs within each level,
    people's curves held fixed: how much the objective moves from the runs' luck alone."""
    from ..analysis.loading import read_runs
    from ..analysis.outcomes import CURVE_MAX_X, PAPER_CONVENTIONS

    data = read_runs(path, first=runs)
    rng = np.random.default_rng(0)
    total = np.zeros(replicates)
    for trial, _ in search.levels:
        _, _, curves = data.outcomes[trial].resampled(rng, replicates, CURVE_MAX_X)
        people = search.people.outcomes[trial].curve(CURVE_MAX_X)
        total += np.abs(curves - people[None, :]).sum(axis=1) / PAPER_CONVENTIONS.abcs_divisor
    return float(np.std(total, ddof=1))


def plot_search(search: Search, result: FitResult, noise: dict[str, dict[str, float]]) -> Path:
    """``search.png``: the best total ABCS so far against candidates, each candidate's score at
    each fidelity, and the chosen candidate's noise at each fidelity."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    best_so_far, lowest = [], math.inf
    for c in result.candidates:
        if c.state == "complete":
            lowest = min(lowest, c.value)
        best_so_far.append(lowest)
    colours = plt.get_cmap("viridis")(np.linspace(0, 0.85, len(search.fidelities)))
    for r, colour in zip(search.fidelities, colours, strict=True):
        xs = [c.number for c in result.candidates if r in c.scores]
        ys = [c.scores[r] for c in result.candidates if r in c.scores]
        a.scatter(xs, ys, s=14, color=colour, label=f"{r} runs per level")
    a.step([c.number for c in result.candidates], best_so_far, where="post", color="black",
           label="best so far (highest fidelity)")  # fmt: skip
    a.set_xlabel("candidate")
    a.set_ylabel("total ABCS (lower is better)")
    a.legend(fontsize=8)
    a.set_title(f"{search.agent}: {len(result.candidates)} candidates", fontsize=10)
    rs = [int(r) for r in noise]
    b.errorbar(rs, [noise[str(r)]["total_abcs"] for r in rs], yerr=[noise[str(r)]["sd"] for r in rs], fmt="o-",
               capsize=4, color="black")  # fmt: skip
    b.set_xscale("log")
    b.set_xticks(rs, [str(r) for r in rs])
    b.minorticks_off()
    b.set_xlabel("runs per level")
    b.set_ylabel("total ABCS ± bootstrap sd")
    b.set_title(f"the chosen candidate ({result.best.number}): the objective's noise", fontsize=10)
    fig.tight_layout()
    path = search.out / "search.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def sensitivity_runs(search: Search) -> int:
    """The sensitivity's default runs per level: the search's second-highest fidelity (its
    highest when it has one), where a candidate's score is already informative but cheap."""
    return search.fidelities[-2] if len(search.fidelities) > 1 else search.fidelities[-1]


def _copy_runs(source: Path, target: Path, runs: int) -> None:
    """``target``: the runs of ``source`` with Idx < ``runs``, in their order, and its record.
    Runs are seeded by (seed, level, index), so these are the runs a replay would play."""
    target.parent.mkdir(parents=True, exist_ok=True)
    with open(source, newline="") as f, open(target, "w", newline="") as g:
        rows = csv.reader(f)
        next(rows)
        g.write(HEADER)
        w = csv.writer(g, lineterminator="\n")
        for row in rows:
            if int(row[1]) < runs:
                w.writerow(row)
    shutil.copyfile(source.with_name(source.name + ".meta.json"), target.with_name(target.name + ".meta.json"))


def run_sensitivity(
    search: Search,
    result: FitResult,
    *,
    points: int = 5,
    runs: int | None = None,
    replicates: int = 1000,
    progress: Callable[[str, Any, int, int], None] | None = None,
) -> list[Sensitivity]:
    """Vary each fitted parameter alone around the chosen configuration (the module docstring);
    writes ``sensitivity/`` (a run file per value), ``sensitivity.csv`` and ``sensitivity.png``.
    ``progress(param, value, done, total)`` follows each value's runs."""
    runs = sensitivity_runs(search) if runs is None else int(runs)
    if points < 2 or runs < 1:
        raise ValueError(f"a sensitivity needs >= 2 points and >= 1 run per level, got {points} and {runs}")
    best = result.best
    folder = search.out / "sensitivity"
    config = search.config(best.params)
    results, rows = [], []
    for param in search.params:
        values = BOUNDS_ALL[param].grid(points, best.params[param])
        mine = value_file(folder / param, param, best.params[param])
        if runs <= best.runs and not mine.exists():
            _copy_runs(search.trial_file(best.number), mine, runs)
        res, _, _ = sensitivity_sweep(
            search.agent, param, values, search.levels, runs, folder / param, search.humans_path,
            base=config, seed=search.seed, executor=search.executor, resume=True, replicates=replicates,
            progress=(lambda v, d, t, p=param: progress(p, v, d, t)) if progress else None,
        )  # fmt: skip
        results.append(res)
        rows += [
            {
                "parameter": param,
                "value": p.value,
                "optimum": p.value == best.params[param],
                "runs": runs,
                "total_abcs": p.total_abcs,
                "ci_low": p.ci[0],
                "ci_high": p.ci[1],
            }  # fmt: skip
            for p in res.points
        ]
    pd.DataFrame(rows).to_csv(search.out / "sensitivity.csv", index=False)
    fig = sensitivity_plot(results)
    fig.suptitle(
        f"{search.agent} around the fitted optimum (dashed): {runs} runs per level, 95 % bootstrap CIs", fontsize=10
    )
    save(fig, search.out / "sensitivity.png")
    return results
