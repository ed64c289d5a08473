"""The paper's model-vs-people metrics (Table 1, Table S1) and PHYRE's AUCCESS.

Per level: average attempts, accuracy, the cumulative solution curve and the Area Between
Cumulative Solutions (ABCS) against people. Across levels (each level weighted equally, S1/S2):
average attempts and accuracy, their RMSE against people, their Pearson r, and total ABCS.
Bootstrap CIs resample participants and runs within each level (seeded). The counting rules are
those of PAPER-METRICS §3; :class:`~virtualtools.analysis.outcomes.Conventions` holds the switches.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..portable import log, seq_sum
from .loading import DataError, Dataset, align_levels, with_guessing_capped
from .outcomes import CURVE_MAX_X, PAPER_CONVENTIONS, Conventions, SampleOutcomes

AUCCESS_MAX_ATTEMPTS = 100  # PHYRE scores attempts 1..100


# ----- the metrics themselves ------------------------------------------------------------------
def abcs(people_curve: Sequence[float], model_curve: Sequence[float], divisor: int = CURVE_MAX_X + 1) -> float:
    """Area between two cumulative solution curves given at x = 1..20 (A2).

    The paper's normalisation divides by 21 (the mean over x = 0..20, both curves 0 at x = 0),
    so identical curves give 0 and "always at once" vs "never" gives 20/21.
    """
    h, m = np.asarray(people_curve, float), np.asarray(model_curve, float)
    if h.shape != m.shape:
        raise ValueError(f"curves differ in length: {h.shape} vs {m.shape}")
    return float(np.abs(h - m).sum() / divisor)


def rmse(a: Sequence[float], b: Sequence[float]) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.sqrt(np.mean((a - b) ** 2)))


def pearson_r(a: Sequence[float], b: Sequence[float]) -> float:
    """Pearson correlation; NaN when either side is constant or there are fewer than 2 levels."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.size < 2 or np.std(a) == 0 or np.std(b) == 0:
        return math.nan
    # Not np.corrcoef: its dot products go through BLAS, whose summation order is the CPU's.
    return float(_rowwise_r(a[None], b[None])[0])


def auccess(curve: Sequence[float]) -> float:
    """PHYRE's AUCCESS of a success curve s_k (share solved within k attempts, k = 1..K):
    sum_k w_k s_k / sum_k w_k with w_k = log(k + 1) - log(k), which weights early attempts most."""
    s = np.asarray(curve, float)
    k = np.arange(1, s.size + 1)
    w = log(k + 1) - log(k)
    return float((w * s).sum() / w.sum())


# ----- scoring datasets ------------------------------------------------------------------------
@dataclass
class LevelScore:
    """One level of one source: its per-level numbers (ABCS is against people; NaN for people)."""

    level: str
    n: int | None
    attempts: float
    accuracy: float
    abcs: float
    auccess: float
    curve: list[float]


@dataclass
class Score:
    """One row of Table 1 (people get NaN in the comparison columns), with its per-level rows and
    bootstrap CIs (``ci[metric] = (low, high)``)."""

    name: str
    source: str
    avg_attempts: float
    accuracy: float
    attempt_rmse: float
    accuracy_rmse: float
    total_abcs: float
    r_attempts: float
    r_accuracy: float
    auccess: float
    levels: list[LevelScore]
    ci: dict[str, tuple[float, float]] = field(default_factory=dict)
    level_ci: dict[str, dict[str, tuple[float, float]]] = field(default_factory=dict)

    def level(self, name: str) -> LevelScore:
        return next(row for row in self.levels if row.level == name)


@dataclass
class Comparison:
    """People and models scored on the same levels: Table 1 (``rows``) and its inputs. Without
    people (``people`` None) the models are scored on their own: every column that compares
    with people is NaN."""

    people: Score | None
    models: list[Score]
    levels: list[str]
    conventions: Conventions
    notes: list[str]
    replicates: int = 0
    seed: int | None = None

    @property
    def rows(self) -> list[Score]:
        return [self.people, *self.models] if self.people is not None else list(self.models)

    def model(self, name: str) -> Score:
        for m in self.models:
            if m.name == name:
                return m
        raise KeyError(f"no model {name!r}; the models are {[m.name for m in self.models]}")


def compare(
    people: Dataset | None,
    models: Sequence[Dataset],
    *,
    conventions: Conventions = PAPER_CONVENTIONS,
    replicates: int = 2000,
    seed: int | None = 0,
    levels: Sequence[str] | None = None,
) -> Comparison:
    """Score ``models`` against ``people`` on the levels they all share (or ``levels``);
    ``people`` None scores the models on their own, on the levels they share.

    Levels people played that a model lacks (FridgeMagnet in the published files) are left out
    of every row, with a note, so that all rows average over the same levels. ``replicates`` = 0
    skips the bootstrap.
    """
    if not models:
        raise DataError("no model to compare with people" if people is not None else "no model to score")
    capped = [with_guessing_capped(m, conventions.guessing_capped) for m in models]
    aligned = [align_levels(people, m) for m in capped] if people is not None else capped
    notes = (list(people.notes) if people is not None else []) + [n for m in aligned for n in m.notes]
    common = set(people.outcomes) if people is not None else set(aligned[0].outcomes)
    for m in aligned:
        common &= set(m.outcomes)
    sources = [people, *aligned] if people is not None else aligned
    if levels is not None:
        missing = {m.source: sorted(set(levels) - set(m.outcomes)) for m in sources}
        for source, lost in missing.items():
            if lost:
                raise DataError(f"has no data for level(s) {lost}", path=source)
        common = set(levels)
    if not common:
        raise DataError(
            "the model files share no level with each other"
            + (" and the people's file: " if people is not None else ": ")
            + "; ".join(f"{m.source}: {m.levels[:6]}" for m in aligned)
        )
    chosen = sorted(common)
    for m in [people] if people is not None else aligned:
        dropped = sorted(set(m.outcomes) - common)
        if dropped and m is people:
            notes.append(f"note: people's level(s) not scored (not in every model file): {dropped}")
        elif dropped:
            notes.append(f"note: {m.name}'s level(s) not scored (not in every model file): {dropped}")
    people_score = _score(people, chosen, None, conventions) if people is not None else None
    model_scores = [_score(m, chosen, people, conventions) for m in aligned]
    comparison = Comparison(people_score, model_scores, chosen, conventions, notes, replicates, seed)
    if replicates > 0:
        _bootstrap(comparison, people, aligned, replicates, seed)
    return comparison


def _score(data: Dataset, levels: list[str], people: Dataset | None, conv: Conventions) -> Score:
    rows = []
    for lvl in levels:
        out = data.outcomes[lvl]
        curve = out.curve(CURVE_MAX_X)
        diff = math.nan if people is None else abcs(people.outcomes[lvl].curve(CURVE_MAX_X), curve, conv.abcs_divisor)
        rows.append(
            LevelScore(
                lvl,
                out.n if isinstance(out, SampleOutcomes) else None,
                out.mean_attempts(),
                out.accuracy(),
                diff,
                auccess(out.curve(AUCCESS_MAX_ATTEMPTS)),
                curve.tolist(),
            )
        )
    att = np.array([r.attempts for r in rows])
    acc = np.array([r.accuracy for r in rows])
    if people is None:
        cmp = dict(
            attempt_rmse=math.nan, accuracy_rmse=math.nan, total_abcs=math.nan, r_attempts=math.nan, r_accuracy=math.nan
        )
    else:
        h_att = np.array([people.outcomes[lvl].mean_attempts() for lvl in levels])
        h_acc = np.array([people.outcomes[lvl].accuracy() for lvl in levels])
        cmp = dict(
            attempt_rmse=rmse(att, h_att),
            accuracy_rmse=rmse(acc, h_acc),
            total_abcs=seq_sum(r.abcs for r in rows),
            r_attempts=pearson_r(att, h_att),
            r_accuracy=pearson_r(acc, h_acc),
        )
    return Score(
        data.name,
        data.source,
        float(att.mean()),
        float(acc.mean()),
        levels=rows,
        auccess=float(np.mean([r.auccess for r in rows])),
        **cmp,
    )


# ----- bootstrap -------------------------------------------------------------------------------
def _bootstrap(
    comparison: Comparison, people: Dataset | None, models: list[Dataset], replicates: int, seed: int | None
) -> None:
    """Percentile 95% CIs: each replicate resamples participants within each level and each
    model's runs within each level (guessing is closed form and is not resampled)."""
    rng = np.random.default_rng(seed)
    levels = comparison.levels
    conv = comparison.conventions

    def draw(data: Dataset):
        per = [data.outcomes[lvl].resampled(rng, replicates, CURVE_MAX_X) for lvl in levels]
        return (np.stack([p[0] for p in per], 1), np.stack([p[1] for p in per], 1), np.stack([p[2] for p in per], 1))

    if people is None:  # the models on their own: their own numbers' CIs only
        for score, data in zip(comparison.models, models, strict=True):
            att, acc, _ = draw(data)
            _set_cis(score, levels, att, acc)
        return
    h_att, h_acc, h_curve = draw(people)
    _set_cis(comparison.people, levels, h_att, h_acc)
    for score, data in zip(comparison.models, models, strict=True):
        att, acc, curve = draw(data)
        _set_cis(score, levels, att, acc)
        per_level_abcs = np.abs(h_curve - curve).sum(axis=2) / conv.abcs_divisor  # (B, levels)
        score.ci["attempt_rmse"] = _interval(np.sqrt(((att - h_att) ** 2).mean(axis=1)))
        score.ci["accuracy_rmse"] = _interval(np.sqrt(((acc - h_acc) ** 2).mean(axis=1)))
        score.ci["total_abcs"] = _interval(per_level_abcs.sum(axis=1))
        score.ci["r_attempts"] = _interval(_rowwise_r(att, h_att))
        score.ci["r_accuracy"] = _interval(_rowwise_r(acc, h_acc))
        for j, lvl in enumerate(levels):
            score.level_ci.setdefault(lvl, {})["abcs"] = _interval(per_level_abcs[:, j])


def _set_cis(score: Score, levels: list[str], att: np.ndarray, acc: np.ndarray) -> None:
    score.ci["avg_attempts"] = _interval(att.mean(axis=1))
    score.ci["accuracy"] = _interval(acc.mean(axis=1))
    for j, lvl in enumerate(levels):
        score.level_ci.setdefault(lvl, {}).update(attempts=_interval(att[:, j]), accuracy=_interval(acc[:, j]))


def _interval(values: np.ndarray) -> tuple[float, float]:
    values = values[np.isfinite(values)]
    if values.size == 0:
        return (math.nan, math.nan)
    low, high = np.percentile(values, [2.5, 97.5])
    return (float(low), float(high))


def _rowwise_r(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    a = a - a.mean(axis=1, keepdims=True)
    b = b - b.mean(axis=1, keepdims=True)
    denom = np.sqrt((a * a).sum(axis=1) * (b * b).sum(axis=1))
    with np.errstate(invalid="ignore", divide="ignore"):
        return (a * b).sum(axis=1) / denom
