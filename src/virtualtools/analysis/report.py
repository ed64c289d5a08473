"""The analysis report: Table 1 with CIs, the per-level table and the figures, as Markdown, HTML
and ``metrics.json``, from a people's file and any number of run files."""

from __future__ import annotations

import html
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

from .. import engine_info
from ..world.files import LAUNCH_SWAP, LAUNCH_SWAP_DEFAULT
from . import figures
from .loading import Dataset, align_levels, read_people, read_runs
from .metrics import Comparison, Score, compare
from .outcomes import PAPER_CONVENTIONS, Conventions
from .placement_maps import level_files, load_levels

MAP_COLUMNS = 5  # levels per placement-map figure


@dataclass
class Report:
    comparison: Comparison
    out_dir: Path
    figures: dict[str, Path] = field(default_factory=dict)

    @property
    def markdown(self) -> Path:
        return self.out_dir / "report.md"

    @property
    def html(self) -> Path:
        return self.out_dir / "report.html"

    @property
    def metrics(self) -> Path:
        return self.out_dir / "metrics.json"


def build_report(
    humans: str | Path,
    models: Mapping[str, str | Path],
    out_dir: str | Path,
    *,
    level_dirs: Sequence[str | Path] = (),
    conventions: Conventions = PAPER_CONVENTIONS,
    replicates: int = 2000,
    seed: int | None = 0,
    launch_swap: bool = LAUNCH_SWAP_DEFAULT,
    level_overrides: Mapping[str, str | Path] | None = None,
) -> Report:
    """Score ``models`` (name -> run file) against ``humans`` and write the report to ``out_dir``.

    Placement maps are drawn when ``level_dirs`` are given (the first run model with placements
    against people); ``launch_swap`` maps Launch_A/B to the swapped files of the published release.
    """
    out = Path(out_dir)
    (out / "figures").mkdir(parents=True, exist_ok=True)
    people = read_people(humans, conventions)
    datasets = [read_runs(path, name) for name, path in models.items()]
    comparison = compare(people, datasets, conventions=conventions, replicates=replicates, seed=seed)
    report = Report(comparison, out)
    report.figures = _write_figures(
        comparison, people, datasets, out / "figures", level_dirs, launch_swap, level_overrides
    )
    report.metrics.write_text(json.dumps(_no_nan(metrics_dict(comparison)), indent=1, default=str, allow_nan=False))
    report.markdown.write_text(_markdown(comparison, report.figures, out))
    report.html.write_text(_html(comparison, report.figures, out))
    return report


def _write_figures(
    comparison: Comparison,
    people: Dataset,
    datasets: list[Dataset],
    where: Path,
    level_dirs,
    launch_swap: bool,
    overrides,
) -> dict[str, Path]:
    out = {
        "Fig. 5: attempts per level": figures.save(figures.attempts_scatter(comparison), where / "attempts.png"),
        "Fig. 6: accuracy per level": figures.save(figures.accuracy_scatter(comparison), where / "accuracy.png"),
    }
    first = comparison.models[0].name
    out[f"Fig. 8: cumulative solutions, people vs {first}"] = figures.save(
        figures.cumulative_curves(comparison, [first]), where / "curves_first_model.png"
    )
    if len(comparison.models) > 1:
        out["Fig. 8: cumulative solutions, people vs all models"] = figures.save(
            figures.cumulative_curves(comparison), where / "curves_all_models.png"
        )
    mapped = next((d for d in datasets if d.placements is not None), None)
    if level_dirs and mapped is not None:
        files = level_files(level_dirs, aliases=LAUNCH_SWAP if launch_swap else {}, overrides=overrides)
        levels = load_levels(files, comparison.levels)
        model = align_levels(people, mapped)
        for k in range(0, len(comparison.levels), MAP_COLUMNS):
            chunk = comparison.levels[k : k + MAP_COLUMNS]
            fig = figures.placement_maps(people, model, levels, names=chunk)
            out[f"Fig. S3: placements, people vs {model.name} ({chunk[0]} to {chunk[-1]})"] = figures.save(
                fig, where / f"placements_{k // MAP_COLUMNS + 1}.png", dpi=90
            )
    return out


# ----- metrics.json ----------------------------------------------------------------------------
def metrics_dict(comparison: Comparison) -> dict:
    """The comparison as the ``metrics.json`` record, with the engine the package ships."""
    return {
        "engine": engine_info(),
        "conventions": asdict(comparison.conventions),
        "bootstrap": {"replicates": comparison.replicates, "seed": comparison.seed},
        "levels": comparison.levels,
        "notes": comparison.notes,
        "rows": [asdict(row) for row in comparison.rows],
    }


def _no_nan(value):
    """NaN (a comparison column of the people's row, a CI that was not computed) as JSON null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _no_nan(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_no_nan(v) for v in value]
    return value


# ----- tables ----------------------------------------------------------------------------------
TABLE1_COLUMNS = [
    ("avg_attempts", "Avg attempts", 2),
    ("attempt_rmse", "Attempt RMSE", 2),
    ("accuracy", "Accuracy", 2),
    ("accuracy_rmse", "Accuracy RMSE", 3),
    ("total_abcs", "Total ABCS", 2),
    ("r_attempts", "r (attempts)", 2),
    ("r_accuracy", "r (accuracy)", 2),
    ("auccess", "AUCCESS", 3),
]


def _cell(score: Score, key: str, digits: int) -> str:
    value = getattr(score, key)
    if isinstance(value, float) and math.isnan(value):
        return "-"
    text = f"{value:.{digits}f}"
    low, high = score.ci.get(key, (math.nan, math.nan))
    if not (math.isnan(low) or math.isnan(high)) and high > low:
        text += f" [{low:.{digits}f}, {high:.{digits}f}]"
    return text


def table1_rows(comparison: Comparison) -> tuple[list[str], list[list[str]]]:
    header = ["Model"] + [title for _, title, _ in TABLE1_COLUMNS]
    rows = [[s.name] + [_cell(s, key, d) for key, _, d in TABLE1_COLUMNS] for s in comparison.rows]
    return header, rows


def level_rows(comparison: Comparison) -> tuple[list[str], list[list[str]]]:
    header = ["Level", "people n", "people attempts", "people accuracy"]
    for m in comparison.models:
        header += [f"{m.name} attempts", f"{m.name} accuracy", f"{m.name} ABCS"]
    rows = []
    for lvl in comparison.levels:
        p = comparison.people.level(lvl)
        row = [lvl, str(p.n), f"{p.attempts:.2f}", f"{p.accuracy:.3f}"]
        for m in comparison.models:
            r = m.level(lvl)
            row += [f"{r.attempts:.2f}", f"{r.accuracy:.3f}", f"{r.abcs:.3f}"]
        rows.append(row)
    totals = ["total", "", "", ""] + [c for m in comparison.models for c in ("", "", f"{m.total_abcs:.3f}")]
    return header, rows + [totals]


def _md_table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def _html_table(header: list[str], rows: list[list[str]]) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _intro(comparison: Comparison) -> list[str]:
    c = comparison.conventions
    boot = (
        f"95% CIs: 2.5-97.5 percentiles of {comparison.replicates} bootstrap replicates (seed {comparison.seed}),"
        " resampling participants and runs within each level."
        if comparison.replicates
        else "No bootstrap."
    )
    return [
        f"{len(comparison.levels)} levels, each weighted equally. {boot}",
        f"Conventions: strict time limit {c.strict_time_limit}, time limit {c.time_limit_ms / 1000:g} s, "
        f"guessing capped {c.guessing_capped}, ABCS divisor {c.abcs_divisor} (PAPER-METRICS.md section 3).",
    ]


def _markdown(comparison: Comparison, figs: dict[str, Path], out: Path) -> str:
    parts = [
        "# Model vs people",
        "",
        *_intro(comparison),
        "",
        "## Table 1",
        "",
        _md_table(*table1_rows(comparison)),
        "",
        "## Per level",
        "",
        _md_table(*level_rows(comparison)),
        "",
        "## Figures",
        "",
    ]
    for title, path in figs.items():
        parts += [f"### {title}", "", f"![{title}]({path.relative_to(out).as_posix()})", ""]
    if comparison.notes:
        parts += ["## Notes", ""] + [f"- {n}" for n in comparison.notes] + [""]
    return "\n".join(parts)


def _html(comparison: Comparison, figs: dict[str, Path], out: Path) -> str:
    style = (
        "body{font-family:sans-serif;max-width:1400px;margin:2em auto}table{border-collapse:collapse;"
        "font-size:13px}td,th{border:1px solid #ccc;padding:3px 6px;text-align:right}"
        "td:first-child{text-align:left}img{max-width:100%}"
    )
    parts = [
        f"<!doctype html><html><head><meta charset='utf-8'><title>Model vs people</title><style>{style}"
        "</style></head><body><h1>Model vs people</h1>"
    ]
    parts += [f"<p>{html.escape(p)}</p>" for p in _intro(comparison)]
    parts += [
        "<h2>Table 1</h2>",
        _html_table(*table1_rows(comparison)),
        "<h2>Per level</h2>",
        _html_table(*level_rows(comparison)),
        "<h2>Figures</h2>",
    ]
    for title, path in figs.items():
        parts.append(
            f"<h3>{html.escape(title)}</h3><img src='{html.escape(path.relative_to(out).as_posix())}' "
            f"alt='{html.escape(title)}'>"
        )
    if comparison.notes:
        parts.append("<h2>Notes</h2><ul>" + "".join(f"<li>{html.escape(n)}</li>" for n in comparison.notes) + "</ul>")
    parts.append("</body></html>")
    return "\n".join(parts)
