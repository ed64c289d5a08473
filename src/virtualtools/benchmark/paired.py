"""Paired comparison of two scored logs on the same setup: over folds (each fold's mean) and
over levels (each test level's metric averaged over the folds that test it), with the paired
t-test and the Wilcoxon signed-rank test (scipy), two-sided."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..analysis.paired import tests as _tests
from .scoring import HEADLINE, LABELS, METRICS, LogError, Result


@dataclass(frozen=True)
class PairedTest:
    """One metric, one unit (``folds`` or ``levels``): means, mean difference B - A, p-values."""

    metric: str
    unit: str
    n: int
    mean_a: float
    mean_b: float
    diff: float
    t_p: float
    wilcoxon_p: float
    # Folds or levels left out because A or B has no value there (NaN), with which lacks it.
    left_out: tuple[tuple[str, str], ...] = ()


def paired(a: Result, b: Result, metrics: tuple[str, ...] = METRICS) -> list[PairedTest]:
    """Paired tests of ``b`` against ``a`` for each metric, over folds and over levels."""
    if a.setup != b.setup:
        raise LogError(f"{a.source} is scored on {a.setup!r} but {b.source} on {b.setup!r}")
    folds = sorted(set(a.per_fold.index) & set(b.per_fold.index))
    if set(a.per_fold.index) != set(b.per_fold.index):
        raise LogError(
            f"{a.source} has folds {sorted(a.per_fold.index)}, {b.source} has {sorted(b.per_fold.index)}: "
            "a paired test needs the same folds"
        )
    out = []
    la = a.per_level.groupby("level")[list(METRICS)].mean()
    lb = b.per_level.groupby("level")[list(METRICS)].mean()
    levels = sorted(set(la.index) & set(lb.index))
    for m in metrics:
        for unit, xa, xb in (
            ("folds", a.per_fold.loc[folds, m].to_numpy(float), b.per_fold.loc[folds, m].to_numpy(float)),
            ("levels", la.loc[levels, m].to_numpy(float), lb.loc[levels, m].to_numpy(float)),
        ):
            ok = np.isfinite(xa) & np.isfinite(xb)
            names = [str(f) for f in folds] if unit == "folds" else levels
            left = tuple(
                (n, "A and B" if not (np.isfinite(va) or np.isfinite(vb)) else "A" if not np.isfinite(va) else "B")
                for n, va, vb, keep in zip(names, xa, xb, ok, strict=True)
                if not keep
            )
            xa, xb = xa[ok], xb[ok]
            t_p, w_p = _tests(xa, xb)
            mean = lambda x: float(x.mean()) if len(x) else math.nan  # noqa: E731
            out.append(PairedTest(m, unit, len(xa), mean(xa), mean(xb), mean(xb - xa), t_p, w_p, left))
    return out


WHY = {
    "sims_per_attempt": "no counted attempt there (only illegal placements), so simulations per attempt is undefined",
}


def _why(t: PairedTest) -> str:
    who = sorted({w for _, w in t.left_out})
    more = len(t.left_out) - 5
    names = ", ".join(n for n, _ in t.left_out[:5]) + (f" and {more} more" if more > 0 else "")
    reason = WHY.get(t.metric, "no value there")
    return (f"{LABELS.get(t.metric, t.metric)} over {t.unit}: {len(t.left_out)} left out ({names}): "
            f"{' / '.join(who)} has {reason}")  # fmt: skip


def table(tests: list[PairedTest], name_a: str = "A", name_b: str = "B") -> str:
    """The tests as aligned text lines, the headline metric first."""
    head = (
        f"{'metric':<26} {'over':<7} {'n':>3} {name_a[:12]:>12} {name_b[:12]:>12} {'B - A':>9} "
        f"{'t p':>8} {'Wilcoxon p':>10}"
    )
    rows = [head]
    for t in sorted(tests, key=lambda t: t.metric != HEADLINE):
        rows.append(
            f"{LABELS.get(t.metric, t.metric):<26} {t.unit:<7} {t.n:>3} {t.mean_a:>12.4f} {t.mean_b:>12.4f} "
            f"{t.diff:>+9.4f} {t.t_p:>8.3g} {t.wilcoxon_p:>10.3g}"
        )
    notes = [_why(t) for t in tests if t.left_out]
    if notes:
        rows += ["", "n is smaller where a metric has no value in one log:", *(f"  {n}" for n in notes)]
    return "\n".join(rows)
