"""The paper's figures from a :class:`~virtualtools.analysis.metrics.Comparison` (matplotlib).

Fig. 5 (attempts, model vs people, per level, with CIs), Fig. 6 (accuracy), Fig. 8 (cumulative
solution curves, one panel per level), Fig. S2 (sensitivity) live here; Fig. 7/S3 placement maps
are in :mod:`.placement_maps` and re-exported. Every function returns a ``Figure`` built without
pyplot (no global state); :func:`save` writes one to PNG.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from .metrics import Comparison, Score
from .outcomes import CURVE_MAX_X
from .placement_maps import TOOL_COLORS, level_files, placement_maps
from .sensitivity import Sensitivity

MODEL_COLORS = ["#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#7f7f7f", "#e377c2"]


def new_figure(width: float, height: float) -> Figure:
    fig = Figure(figsize=(width, height), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def save(fig: Figure, path: str | Path, dpi: int = 120) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi, bbox_inches="tight")
    return path


def _models(comparison: Comparison, names: Sequence[str] | None) -> list[Score]:
    return comparison.models if names is None else [comparison.model(n) for n in names]


def _grid(n: int, max_cols: int) -> tuple[int, int]:
    cols = min(n, max_cols)
    return math.ceil(n / cols), cols


def _err(score: Score, levels: list[str], metric: str, values: np.ndarray) -> np.ndarray | None:
    """Asymmetric error bars from the per-level bootstrap CIs (None when there are none)."""
    if not all(metric in score.level_ci.get(lvl, {}) for lvl in levels):
        return None
    lows = np.array([score.level_ci[lvl][metric][0] for lvl in levels])
    highs = np.array([score.level_ci[lvl][metric][1] for lvl in levels])
    return np.vstack([values - lows, highs - values]).clip(min=0)


def _per_level_scatter(
    comparison: Comparison, models: Sequence[str] | None, metric: str, label: str, limits: tuple[float, float]
) -> Figure:
    rows = _models(comparison, models)
    nrows, ncols = _grid(len(rows), 4)
    fig = new_figure(3.0 * ncols, 3.0 * nrows)
    axes = np.atleast_1d(fig.subplots(nrows, ncols, squeeze=False)).ravel()
    levels = comparison.levels
    people = np.array([getattr(comparison.people.level(lvl), metric) for lvl in levels])
    for k, (ax, score) in enumerate(zip(axes, rows, strict=False)):
        model = np.array([getattr(score.level(lvl), metric) for lvl in levels])
        ax.plot(limits, limits, color="0.6", lw=0.8, ls="--", zorder=0)
        ax.errorbar(
            people,
            model,
            xerr=_err(comparison.people, levels, metric, people),
            yerr=_err(score, levels, metric, model),
            fmt="o",
            ms=4,
            color=MODEL_COLORS[k % 8],
            ecolor="0.5",
            elinewidth=0.7,
            capsize=0,
        )
        for i, (x, y) in enumerate(zip(people, model, strict=True)):
            ax.annotate(str(i + 1), (x, y), xytext=(3, 2), textcoords="offset points", fontsize=6)
        stat = score.r_attempts if metric == "attempts" else score.r_accuracy
        ax.set_title(f"{score.name} (r = {stat:.2f})", fontsize=9)
        ax.set_xlim(limits)
        ax.set_ylim(limits)
        ax.set_aspect("equal")
        ax.set_xlabel(f"People: {label}", fontsize=8)
        ax.set_ylabel(f"Model: {label}", fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in axes[len(rows) :]:
        ax.set_visible(False)
    key = ", ".join(f"{i + 1} {lvl}" for i, lvl in enumerate(levels))
    fig.suptitle(f"{label.capitalize()} per level (bars: 95% CI)", fontsize=10)
    fig.text(0.5, -0.01, key, ha="center", va="top", fontsize=6, wrap=True)
    return fig


def attempts_scatter(comparison: Comparison, models: Sequence[str] | None = None) -> Figure:
    """Fig. 5: average attempts per level, model (y) against people (x), one panel per model."""
    top = max(10.0, max(r.attempts for s in comparison.rows for r in s.levels)) + 0.5
    return _per_level_scatter(comparison, models, "attempts", "attempts", (0.0, top))


def accuracy_scatter(comparison: Comparison, models: Sequence[str] | None = None) -> Figure:
    """Fig. 6: accuracy per level, model (y) against people (x), one panel per model."""
    return _per_level_scatter(comparison, models, "accuracy", "accuracy", (-0.03, 1.03))


def cumulative_curves(comparison: Comparison, models: Sequence[str] | None = None) -> Figure:
    """Fig. 8: share solved within x placements, people (black, where there are people's data)
    vs models, one panel per level."""
    rows = _models(comparison, models)
    levels = comparison.levels
    people = comparison.people
    nrows, ncols = _grid(len(levels), 5)
    fig = new_figure(2.3 * ncols, 2.0 * nrows + 0.5)
    axes = np.atleast_1d(fig.subplots(nrows, ncols, squeeze=False, sharex=True, sharey=True)).ravel()
    xs = np.arange(0, CURVE_MAX_X + 1)
    one = len(rows) == 1 and people is not None  # one model against people: its ABCS in the titles
    for ax, lvl in zip(axes, levels, strict=False):
        if people is not None:
            ax.step(xs, np.r_[0.0, people.level(lvl).curve], where="post", color="black", lw=1.6, label="people")
        for k, score in enumerate(rows):
            row = score.level(lvl)
            ax.step(
                xs,
                np.r_[0.0, row.curve],
                where="post",
                color=MODEL_COLORS[k % 8],
                lw=1.1,
                label=f"{score.name} (ABCS {row.abcs:.3f})" if one else score.name,
            )
        if one:
            ax.set_title(f"{lvl}  ABCS {rows[0].level(lvl).abcs:.3f}", fontsize=8)
        elif len(rows) == 1:
            ax.set_title(f"{lvl}  solved {rows[0].level(lvl).accuracy:.0%}", fontsize=8)
        else:
            ax.set_title(lvl, fontsize=8)
        ax.set_xlim(0, CURVE_MAX_X)
        ax.set_ylim(0, 1.02)
        ax.axvline(10, color="0.85", lw=0.6, zorder=0)  # the models' 10-placement limit
        ax.tick_params(labelsize=7)
    for ax in axes[len(levels) :]:
        ax.set_visible(False)
    handles, labels = axes[0].get_legend_handles_labels()
    if one:
        labels = ["people", rows[0].name]
    fig.legend(handles, labels, loc="outside upper center", ncols=min(len(labels), 8), fontsize=8)
    fig.supxlabel("placements", fontsize=9)
    fig.supylabel("share solved", fontsize=9)
    return fig


def per_level_bars(comparison: Comparison) -> Figure:
    """Each model's average attempts and accuracy per level, as grouped bars with their 95 %
    CIs (the models on their own, without people)."""
    rows, levels = comparison.models, comparison.levels
    fig = new_figure(max(6.0, 0.45 * len(levels) * max(1, len(rows)) ** 0.5 + 2), 5.2)
    top, bottom = fig.subplots(2, 1, sharex=True)
    x = np.arange(len(levels))
    width = 0.8 / len(rows)
    for k, score in enumerate(rows):
        for ax, metric in ((top, "attempts"), (bottom, "accuracy")):
            values = np.array([getattr(score.level(lvl), metric) for lvl in levels])
            ax.bar(
                x + (k - (len(rows) - 1) / 2) * width,
                values,
                width,
                yerr=_err(score, levels, metric, values),
                color=MODEL_COLORS[k % 8],
                ecolor="0.4",
                error_kw={"elinewidth": 0.7},
                label=score.name,
            )
    top.set_ylabel("average attempts (an unsolved run counts 10)", fontsize=8)
    top.set_ylim(0, 11.5)
    bottom.set_ylabel("share solved", fontsize=8)
    bottom.set_ylim(0, 1.05)
    bottom.set_xticks(x, levels, rotation=45, ha="right", fontsize=8)
    for ax in (top, bottom):
        ax.tick_params(labelsize=7)
    top.legend(fontsize=8, ncols=min(len(rows), 4))
    fig.suptitle("Per level (bars: 95% CI)", fontsize=10)
    return fig


def sensitivity_plot(result: Sensitivity | Sequence[Sensitivity]) -> Figure:
    """Fig. S2: total ABCS (line) and its 95% CI (grey band) against each parameter's value; the
    default value is a dashed line. Non-numeric values are spaced evenly."""
    results = [result] if isinstance(result, Sensitivity) else list(result)
    nrows, ncols = _grid(len(results), 4)
    fig = new_figure(3.2 * ncols, 2.8 * nrows)
    axes = np.atleast_1d(fig.subplots(nrows, ncols, squeeze=False)).ravel()
    for ax, res in zip(axes, results, strict=False):
        numeric = all(isinstance(v, int | float) and not isinstance(v, bool) for v in res.values)
        xs = np.array(res.values, float) if numeric else np.arange(len(res.points))
        order = np.argsort(xs)
        xs = xs[order]
        ys = np.array([res.points[i].total_abcs for i in order])
        lo = np.array([res.points[i].ci[0] for i in order])
        hi = np.array([res.points[i].ci[1] for i in order])
        ax.fill_between(xs, lo, hi, color="0.8", lw=0)
        ax.plot(xs, ys, "o-", color="black", ms=4, lw=1.2)
        if res.default is not None:
            x0 = (
                float(res.default)
                if numeric
                else (res.values.index(res.default) if res.default in res.values else None)
            )
            if x0 is not None:
                ax.axvline(x0, color="0.3", ls="--", lw=1)
        if not numeric:
            ax.set_xticks(xs, [str(res.points[i].value) for i in order], rotation=20, fontsize=7, ha="right")
        ax.set_xlabel(res.parameter or "value", fontsize=9)
        ax.set_ylabel("total ABCS", fontsize=9)
        ax.set_ylim(bottom=0)
        ax.tick_params(labelsize=7)
    for ax in axes[len(results) :]:
        ax.set_visible(False)
    return fig


__all__ = [
    "MODEL_COLORS",
    "TOOL_COLORS",
    "accuracy_scatter",
    "attempts_scatter",
    "cumulative_curves",
    "level_files",
    "new_figure",
    "placement_maps",
    "save",
    "sensitivity_plot",
]
