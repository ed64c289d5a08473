"""``vtools fit --cv K``: how well a fitted model transfers to levels it was not fitted on.

The levels are dealt into ``K`` folds (a permutation seeded by the search's seed, then every
K-th level). For each fold the whole search (experiment/fit.py, with the same parameters,
fidelities, budget and seed) is run on the other folds' levels in ``cv/fold<k>/``, and its chosen
configuration then plays the fold's own levels at the highest fidelity with the same run seeds
(``cv/fold<k>/heldout/tNNNN.csv``, N the chosen candidate). Each level is thus scored twice:
*held out*, by the configuration fitted without it, and *in sample*, by the configurations
fitted with it (their mean when K > 2). ``cv.csv`` has one row per level, ``cv.json`` the
totals, ``cv.png`` the two side by side. Every fold's search and held-out run file resume, so
``--resume`` continues a stopped cross-validation, and ``--resume`` with a larger ``--budget``
continues each fold's search (a new choice gets its own held-out file). With K = 2 on the
paper's 20 levels this is "fit on 10, score the other 10, both ways".

The folds' samplers are seeded as the search's (experiment/fit.py), so their random start-up
candidates (``STARTUP``) are the same points whatever the levels, and so are TPE's later
proposals while the folds rank their trials alike. A small budget therefore compares the same few
configurations on each fold, and folds that choose the same one score every level alike held out
and in sample: the budget must let the folds' searches part (docs/fitting.md item 13).
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..world import Level
from .fit import Candidate, FitError, FitResult, Search, run_search
from .fit_outputs import write_outputs
from .runner import run_sweep


@dataclass
class CrossValidation:
    """Per level: its fold, its held-out and in-sample ABCS; and each fold's search."""

    table: pd.DataFrame
    folds: list[FitResult]
    heldout_total: float
    insample_total: float


def folds(levels: Sequence[tuple[str, Level]], k: int, seed: int) -> list[list[tuple[str, Level]]]:
    """The levels dealt into ``k`` folds: a seeded permutation, then every k-th level."""
    if isinstance(k, bool) or not isinstance(k, int) or not 2 <= k <= len(levels):
        raise FitError(f"--cv is a number of folds from 2 to the number of levels ({len(levels)}), got {k!r}")
    order = np.random.default_rng(np.random.SeedSequence([seed, 0xC5])).permutation(len(levels))
    return [[levels[int(i)] for i in order[f::k]] for f in range(k)]


def heldout_file(fold_dir: Path, candidate: int) -> Path:
    """The held-out runs of a fold's chosen candidate: ``heldout/tNNNN.csv`` in the fold's folder."""
    return fold_dir / "heldout" / f"t{candidate:04d}.csv"


def _level_abcs(search: Search, path: Path, runs: int) -> dict[str, float]:
    return {row.level: row.abcs for row in search.score(path, runs).levels}


def cross_validate(
    search: Search,
    k: int,
    budget: int,
    *,
    resume: bool = False,
    progress: Callable[[int, int, int, Candidate | None], None] | None = None,
) -> CrossValidation:
    """Run the K-fold cross-validation of ``search`` (the module docstring); ``progress(fold,
    done, budget, best)`` follows each fold's search."""
    parts = folds(search.levels, k, search.seed)
    runs = search.fidelities[-1]
    root = search.out / "cv"
    if root.exists() and not resume:
        raise FitError(f"{root} holds a cross-validation already; pass --resume to continue it")
    heldout: dict[str, float] = {}
    insample: dict[str, list[float]] = {}
    fold_of: dict[str, int] = {}
    results = []
    for f, test in enumerate(parts):
        train = [lv for g, part in enumerate(parts) if g != f for lv in part]
        sub = search.on(train, root / f"fold{f}")
        report = (lambda d, t, b, f=f: progress(f, d, t, b)) if progress else None
        result = run_search(sub, budget, resume=resume, progress=report)
        write_outputs(sub, result)
        results.append(result)
        for level, abcs in _level_abcs(sub, sub.trial_file(result.best.number), runs).items():
            insample.setdefault(level, []).append(abcs)
        # One file per chosen candidate: a search resumed with a larger budget may choose another,
        # whose held-out runs are a different sweep (the runner would refuse to extend the old one).
        out = heldout_file(sub.out, result.best.number)
        out.parent.mkdir(parents=True, exist_ok=True)
        run_sweep(search.agent, test, runs, out, config=sub.config(result.best.params), seed=search.seed,
                  attempts=search.attempts, executor=search.executor, resume=True)  # fmt: skip
        tested = search.on(test, sub.out)
        for level, abcs in _level_abcs(tested, out, runs).items():
            heldout[level], fold_of[level] = abcs, f
    names = [t for t, _ in search.levels]
    table = pd.DataFrame(
        {
            "level": names,
            "fold": [fold_of[t] for t in names],
            "heldout_abcs": [heldout[t] for t in names],
            "insample_abcs": [float(np.mean(insample[t])) for t in names],
        }
    )
    table.to_csv(search.out / "cv.csv", index=False)
    cv = CrossValidation(table, results, float(table["heldout_abcs"].sum()), float(table["insample_abcs"].sum()))
    summary: dict[str, Any] = {
        "folds": k,
        "runs_per_level": runs,
        "heldout_total_abcs": cv.heldout_total,
        "insample_total_abcs": cv.insample_total,
        "per_fold": [
            {
                "fold": f,
                "test_levels": [t for t, _ in part],
                "chosen_candidate": results[f].best.number,
                "chosen": results[f].best.params,
                "heldout_runs": heldout_file(root / f"fold{f}", results[f].best.number)
                .relative_to(search.out)
                .as_posix(),
                "train_total_abcs": results[f].best.value,
                "test_total_abcs": float(table.loc[table["fold"] == f, "heldout_abcs"].sum()),
            }  # fmt: skip
            for f, part in enumerate(parts)
        ],
    }
    (search.out / "cv.json").write_text(json.dumps(summary, indent=1) + "\n")
    plot_cv(cv, search.out / "cv.png", search.agent)
    return cv


def plot_cv(cv: CrossValidation, path: Path, agent: str) -> Path:
    """``cv.png``: each level's ABCS in sample and held out, levels grouped by fold."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = cv.table.sort_values(["fold", "level"]).reset_index(drop=True)
    x = np.arange(len(t))
    fig, ax = plt.subplots(figsize=(max(6, 0.45 * len(t) + 2), 4))
    ax.bar(x - 0.2, t["insample_abcs"], 0.4, color="0.6", label=f"in sample (total {cv.insample_total:.2f})")
    ax.bar(x + 0.2, t["heldout_abcs"], 0.4, color="tab:red", label=f"held out (total {cv.heldout_total:.2f})")
    ax.set_xticks(x, [f"{lv} ({f})" for lv, f in zip(t["level"], t["fold"], strict=True)], rotation=60,
                  ha="right", fontsize=7)  # fmt: skip
    ax.set_ylabel("ABCS against people (lower is better)")
    ax.set_title(f"{agent}: {len(cv.folds)}-fold cross-validation over levels (fold in brackets)", fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
