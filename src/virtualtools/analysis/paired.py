"""Tests of one model against another: over levels, for a metric measured per level, the mean
difference B - A with the paired t-test and the Wilcoxon signed-rank test; within a level, from
the runs, Fisher's exact test of the solved counts and the Mann-Whitney U test of the attempts
(scipy, two-sided). The report's model-vs-model tables and the benchmark's ``vtools compare``
use them."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .loading import Dataset
from .metrics import Comparison
from .outcomes import SampleOutcomes

# Per-level metrics of a Score's levels that a pair of models can be compared on.
LEVEL_METRICS = {"attempts": "avg attempts", "accuracy": "accuracy", "auccess": "AUCCESS", "abcs": "ABCS"}


def tests(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """(paired t-test p, Wilcoxon signed-rank p) of ``b`` against ``a``; NaN where undefined (fewer
    than 2 pairs, or no difference at all)."""
    from scipy import stats

    d = b - a
    if len(d) < 2 or np.allclose(d, 0):
        return math.nan, math.nan
    t_p = float(stats.ttest_rel(b, a).pvalue)
    try:
        w_p = float(stats.wilcoxon(b, a).pvalue)
    except ValueError:
        w_p = math.nan
    return t_p, w_p


@dataclass(frozen=True)
class LevelPair:
    """Model ``b`` against model ``a`` on one per-level metric, over ``n`` levels."""

    a: str
    b: str
    metric: str
    n: int
    mean_a: float
    mean_b: float
    diff: float
    t_p: float
    wilcoxon_p: float


def model_pairs(comparison: Comparison) -> list[LevelPair]:
    """Every model after the first against the first, on each per-level metric (ABCS only with
    people), over the comparison's levels."""
    if len(comparison.models) < 2:
        return []
    first, levels = comparison.models[0], comparison.levels
    metrics = [m for m in LEVEL_METRICS if m != "abcs" or comparison.people is not None]
    out = []
    for other in comparison.models[1:]:
        for m in metrics:
            xa = np.array([getattr(first.level(lv), m) for lv in levels], float)
            xb = np.array([getattr(other.level(lv), m) for lv in levels], float)
            ok = np.isfinite(xa) & np.isfinite(xb)
            xa, xb = xa[ok], xb[ok]
            t_p, w_p = tests(xa, xb)
            mean = lambda x: float(x.mean()) if len(x) else math.nan  # noqa: E731
            out.append(LevelPair(first.name, other.name, m, len(xa), mean(xa), mean(xb), mean(xb - xa), t_p, w_p))
    return out


@dataclass(frozen=True)
class RunPair:
    """Model ``b`` against model ``a`` on one level, from their runs: solved counts (Fisher's
    exact test) and attempts per run (Mann-Whitney U), two-sided."""

    level: str
    a: str
    b: str
    solved_a: int
    n_a: int
    solved_b: int
    n_b: int
    attempts_a: float
    attempts_b: float
    fisher_p: float
    mann_whitney_p: float


def run_pairs(models: Sequence[Dataset], levels: Sequence[str]) -> list[RunPair]:
    """Every model after the first against the first on each level, where both have runs
    (the closed-form guessing baseline has none)."""
    from scipy import stats

    out = []
    first = models[0]
    for other in models[1:]:
        for lvl in levels:
            a, b = first.outcomes.get(lvl), other.outcomes.get(lvl)
            if not (isinstance(a, SampleOutcomes) and isinstance(b, SampleOutcomes)):
                continue
            sa, sb = int(a.solved.sum()), int(b.solved.sum())
            fisher = float(stats.fisher_exact([[sa, a.n - sa], [sb, b.n - sb]]).pvalue)
            same = np.array_equal(np.unique(a.attempts), np.unique(b.attempts)) and len(np.unique(a.attempts)) == 1
            mw = math.nan if same else float(stats.mannwhitneyu(a.attempts, b.attempts).pvalue)
            out.append(
                RunPair(lvl, first.name, other.name, sa, a.n, sb, b.n, a.mean_attempts(), b.mean_attempts(), fisher, mw)
            )
    return out
