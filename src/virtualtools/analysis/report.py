"""The analysis report: Table 1 with CIs, the per-level table and the figures, as Markdown, HTML
and ``metrics.json``, from any number of run files, against a people's file or on their own
(then the model-only tables, solution curves and placement maps); the paper's printed values
beside ours on its levels, and each model tested against the first."""

from __future__ import annotations

import html
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

from ..world.files import LAUNCH_SWAP, LAUNCH_SWAP_DEFAULT
from ..world.versions import engine_info
from . import figures, paper
from .loading import Dataset, align_levels, read_people, read_runs
from .metrics import Comparison, Score, compare
from .outcomes import PAPER_CONVENTIONS, Conventions
from .paired import LEVEL_METRICS, RunPair, model_pairs, run_pairs
from .placement_maps import level_files, load_levels

MAP_COLUMNS = 5  # levels per placement-map figure
RUN_TEST_LEVELS = 10  # up to this many levels, each model is also tested against the first level by level
PAIRED_LEVELS = 5  # from this many levels on, the tests over levels are reported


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
    humans: str | Path | None,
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
    """Score ``models`` (name -> run file) against ``humans`` (None: the models on their own) and
    write the report to ``out_dir``.

    Placement maps are drawn when ``level_dirs`` are given (the first run model with placements,
    against people where there are people); ``launch_swap`` maps Launch_A/B to the swapped files
    of the published release. On the paper's 20 levels the paper's printed values stand beside
    ours (``analysis.paper``); with two models or more, each is tested against the first.
    """
    out = Path(out_dir)
    (out / "figures").mkdir(parents=True, exist_ok=True)
    people = read_people(humans, conventions) if humans is not None else None
    datasets = [read_runs(path, name) for name, path in models.items()]
    comparison = compare(people, datasets, conventions=conventions, replicates=replicates, seed=seed)
    report = Report(comparison, out)
    report.figures = _write_figures(
        comparison, people, datasets, out / "figures", level_dirs, launch_swap, level_overrides
    )
    aligned = [align_levels(people, d) for d in datasets] if people is not None else datasets
    runs = run_pairs(aligned, comparison.levels) if len(comparison.levels) <= RUN_TEST_LEVELS else []
    report.metrics.write_text(
        json.dumps(_no_nan(metrics_dict(comparison, runs)), indent=1, default=str, allow_nan=False)
    )
    report.markdown.write_text(_markdown(comparison, report.figures, out, runs))
    report.html.write_text(_html(comparison, report.figures, out, runs))
    return report


def _write_figures(
    comparison: Comparison,
    people: Dataset | None,
    datasets: list[Dataset],
    where: Path,
    level_dirs,
    launch_swap: bool,
    overrides,
) -> dict[str, Path]:
    first = comparison.models[0].name
    if people is not None:
        out = {
            "Fig. 5: attempts per level": figures.save(figures.attempts_scatter(comparison), where / "attempts.png"),
            "Fig. 6: accuracy per level": figures.save(figures.accuracy_scatter(comparison), where / "accuracy.png"),
        }
        out[f"Fig. 8: cumulative solutions, people vs {first}"] = figures.save(
            figures.cumulative_curves(comparison, [first]), where / "curves_first_model.png"
        )
    else:
        out = {
            "Attempts and accuracy per level": figures.save(figures.per_level_bars(comparison), where / "levels.png"),
            f"Cumulative solutions, {first}": figures.save(
                figures.cumulative_curves(comparison, [first]), where / "curves_first_model.png"
            ),
        }
    if len(comparison.models) > 1:
        who = "people vs all models" if people is not None else "all models"
        out[f"Fig. 8: cumulative solutions, {who}"] = figures.save(
            figures.cumulative_curves(comparison), where / "curves_all_models.png"
        )
    mapped = next((d for d in datasets if d.placements is not None), None)
    if level_dirs and mapped is not None:
        files = level_files(level_dirs, aliases=LAUNCH_SWAP if launch_swap else {}, overrides=overrides)
        levels = load_levels(files, comparison.levels)
        model = align_levels(people, mapped) if people is not None else mapped
        who = f"people vs {model.name}" if people is not None else model.name
        for k in range(0, len(comparison.levels), MAP_COLUMNS):
            chunk = comparison.levels[k : k + MAP_COLUMNS]
            fig = figures.placement_maps(people, model, levels, names=chunk)
            out[f"Fig. S3: placements, {who} ({chunk[0]} to {chunk[-1]})"] = figures.save(
                fig, where / f"placements_{k // MAP_COLUMNS + 1}.png", dpi=90
            )
    return out


# ----- metrics.json ----------------------------------------------------------------------------
def metrics_dict(comparison: Comparison, runs: Sequence[RunPair] = ()) -> dict:
    """The comparison as the ``metrics.json`` record, with the engine the package ships."""
    return {
        "engine": engine_info(),
        "conventions": asdict(comparison.conventions),
        "bootstrap": {"replicates": comparison.replicates, "seed": comparison.seed},
        "levels": comparison.levels,
        "people": comparison.people is not None,
        "notes": comparison.notes,
        "rows": [asdict(row) for row in comparison.rows],
        "pairs": [asdict(p) for p in model_pairs(comparison)] if len(comparison.levels) >= PAIRED_LEVELS else [],
        "pairs_per_level": [asdict(p) for p in runs],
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


COMPARING = {"attempt_rmse", "accuracy_rmse", "total_abcs", "r_attempts", "r_accuracy"}  # need people


def _columns(comparison: Comparison) -> list[tuple[str, str, int]]:
    if comparison.people is not None:
        return TABLE1_COLUMNS
    return [c for c in TABLE1_COLUMNS if c[0] not in COMPARING]


def table1_rows(comparison: Comparison) -> tuple[list[str], list[list[str]]]:
    cols = _columns(comparison)
    header = ["Model"] + [title for _, title, _ in cols]
    rows = [[s.name] + [_cell(s, key, d) for key, _, d in cols] for s in comparison.rows]
    return header, rows


def level_rows(comparison: Comparison) -> tuple[list[str], list[list[str]]]:
    with_people = comparison.people is not None
    header = ["Level"] + (["people n", "people attempts", "people accuracy"] if with_people else [])
    for m in comparison.models:
        header += [f"{m.name} attempts", f"{m.name} accuracy"] + ([f"{m.name} ABCS"] if with_people else [])
    rows = []
    for lvl in comparison.levels:
        row = [lvl]
        if with_people:
            p = comparison.people.level(lvl)
            row += [str(p.n), f"{p.attempts:.2f}", f"{p.accuracy:.3f}"]
        for m in comparison.models:
            r = m.level(lvl)
            row += [f"{r.attempts:.2f}", f"{r.accuracy:.3f}"] + ([f"{r.abcs:.3f}"] if with_people else [])
        rows.append(row)
    if with_people:
        rows.append(["total", "", "", ""] + [c for m in comparison.models for c in ("", "", f"{m.total_abcs:.3f}")])
    return header, rows


def _on_paper_levels(comparison: Comparison) -> bool:
    return sorted(comparison.levels) == sorted(paper.PAPER_LEVELS)


def paper_rows(comparison: Comparison) -> tuple[list[str], list[list[str]]] | None:
    """Table 1 beside the paper's printed Table 1, for the rows the paper has (None off its levels)."""
    if not _on_paper_levels(comparison):
        return None
    keys = [k for k, _, _ in TABLE1_COLUMNS if k != "auccess" and (comparison.people is not None or k not in COMPARING)]
    titles = {k: t for k, t, _ in TABLE1_COLUMNS}
    digits = {k: d for k, _, d in TABLE1_COLUMNS}
    header = ["Model", "paper's row"] + [f"{titles[k]}: ours / paper" for k in keys]
    rows = []
    for score in comparison.rows:
        row = "Human" if score is comparison.people else paper.paper_model(score.name)
        printed = paper.table1(row) if row else {}
        if not printed:
            continue
        cells = [score.name, row]
        for k in keys:
            ours = getattr(score, k)
            theirs = printed.get(k)
            d = digits[k]
            left = "-" if isinstance(ours, float) and math.isnan(ours) else f"{ours:.{d}f}"
            cells.append(f"{left} / {theirs[0]:.{d}f}" if theirs else f"{left} / -")
        rows.append(cells)
    return (header, rows) if rows else None


def paper_level_rows(comparison: Comparison) -> tuple[list[str], list[list[str]]] | None:
    """Per-level ABCS beside the paper's Table S1 (re-aligned, analysis.paper), for the models the
    paper has; None without people or off the paper's levels."""
    if comparison.people is None or not _on_paper_levels(comparison):
        return None
    pairs = [(m, paper.abcs_per_level(paper.paper_model(m.name) or "")) for m in comparison.models]
    pairs = [(m, s1) for m, s1 in pairs if s1]
    if not pairs:
        return None
    header = ["Level"] + [f"{m.name}: ours / paper" for m, _ in pairs]
    rows = [[lvl] + [f"{m.level(lvl).abcs:.3f} / {s1[lvl]:.3f}" for m, s1 in pairs] for lvl in comparison.levels]
    rows.append(["total"] + [f"{m.total_abcs:.3f} / {sum(s1.values()):.3f}" for m, s1 in pairs])
    return header, rows


def pair_rows(comparison: Comparison) -> tuple[list[str], list[list[str]]] | None:
    """Each model against the first, per-level metric by metric (paired tests over levels; from
    PAIRED_LEVELS levels on)."""
    pairs = model_pairs(comparison) if len(comparison.levels) >= PAIRED_LEVELS else []
    if not pairs:
        return None
    header = ["A", "B", "metric", "levels", "A mean", "B mean", "B - A", "paired t p", "Wilcoxon p"]
    rows = [
        [
            p.a,
            p.b,
            LEVEL_METRICS[p.metric],
            str(p.n),
            f"{p.mean_a:.3f}",
            f"{p.mean_b:.3f}",
            f"{p.diff:+.3f}",
            f"{p.t_p:.3g}",
            f"{p.wilcoxon_p:.3g}",
        ]  # fmt: skip
        for p in pairs
    ]
    return header, rows


def run_rows(runs: Sequence[RunPair]) -> tuple[list[str], list[list[str]]] | None:
    """Each model against the first, level by level, from their runs."""
    if not runs:
        return None
    header = ["Level", "A", "B", "A solved", "B solved", "Fisher p", "A attempts", "B attempts", "Mann-Whitney p"]
    rows = [
        [
            r.level,
            r.a,
            r.b,
            f"{r.solved_a}/{r.n_a}",
            f"{r.solved_b}/{r.n_b}",
            f"{r.fisher_p:.3g}",
            f"{r.attempts_a:.2f}",
            f"{r.attempts_b:.2f}",
            f"{r.mann_whitney_p:.3g}" if math.isfinite(r.mann_whitney_p) else "– (every run the same)",
        ]  # fmt: skip
        for r in runs
    ]
    return header, rows


def _sections(
    comparison: Comparison, runs: Sequence[RunPair] = ()
) -> list[tuple[str, tuple[list[str], list[list[str]]]]]:
    """The report's tables, in order: (title, (header, rows))."""
    out = [("Table 1" if comparison.people is not None else "The models", table1_rows(comparison))]
    beside = paper_rows(comparison)
    if beside:
        out.append(("Table 1 beside the paper's", beside))
    out.append(("Per level", level_rows(comparison)))
    s1 = paper_level_rows(comparison)
    if s1:
        out.append(("ABCS per level beside the paper's Table S1", s1))
    pairs = pair_rows(comparison)
    if pairs:
        out.append((f"Each model against {comparison.models[0].name} (paired over levels)", pairs))
    per_level = run_rows(runs)
    if per_level:
        out.append((f"Each model against {comparison.models[0].name}, level by level (their runs)", per_level))
    return out


def _md_table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def _html_table(header: list[str], rows: list[list[str]]) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _title(comparison: Comparison) -> str:
    return "Model vs people" if comparison.people is not None else "Models (no people's data)"


def _intro(comparison: Comparison) -> list[str]:
    c = comparison.conventions
    resampled = "participants and runs" if comparison.people is not None else "runs"
    boot = (
        f"95% CIs: 2.5-97.5 percentiles of {comparison.replicates} bootstrap replicates (seed {comparison.seed}),"
        f" resampling {resampled} within each level."
        if comparison.replicates
        else "No bootstrap."
    )
    lines = [
        f"{len(comparison.levels)} level{'s' * (len(comparison.levels) != 1)}, each weighted equally. {boot}",
        f"Conventions: strict time limit {c.strict_time_limit}, time limit {c.time_limit_ms / 1000:g} s, "
        f"guessing capped {c.guessing_capped}, ABCS divisor {c.abcs_divisor} (PAPER-METRICS.md section 3).",
    ]
    if comparison.people is None:
        lines.append("No people's data was given: the columns that compare a model with people are left out.")
    if _on_paper_levels(comparison):
        lines.append(
            "The paper's printed values (Table 1, Table S1 re-aligned as analysis/paper.py says) stand beside ours."
        )
    return lines


def _markdown(comparison: Comparison, figs: dict[str, Path], out: Path, runs: Sequence[RunPair] = ()) -> str:
    parts = [f"# {_title(comparison)}", "", *_intro(comparison), ""]
    for title, table in _sections(comparison, runs):
        parts += [f"## {title}", "", _md_table(*table), ""]
    parts += ["## Figures", ""]
    for title, path in figs.items():
        parts += [f"### {title}", "", f"![{title}]({path.relative_to(out).as_posix()})", ""]
    if comparison.notes:
        parts += ["## Notes", ""] + [f"- {n}" for n in comparison.notes] + [""]
    return "\n".join(parts)


def _html(comparison: Comparison, figs: dict[str, Path], out: Path, runs: Sequence[RunPair] = ()) -> str:
    style = (
        "body{font-family:sans-serif;max-width:1400px;margin:2em auto}table{border-collapse:collapse;"
        "font-size:13px}td,th{border:1px solid #ccc;padding:3px 6px;text-align:right}"
        "td:first-child{text-align:left}img{max-width:100%}"
    )
    title = html.escape(_title(comparison))
    parts = [
        f"<!doctype html><html><head><meta charset='utf-8'><title>{title}</title><style>{style}"
        f"</style></head><body><h1>{title}</h1>"
    ]
    parts += [f"<p>{html.escape(p)}</p>" for p in _intro(comparison)]
    for name, table in _sections(comparison, runs):
        parts += [f"<h2>{html.escape(name)}</h2>", _html_table(*table)]
    parts.append("<h2>Figures</h2>")
    for name, path in figs.items():
        parts.append(
            f"<h3>{html.escape(name)}</h3><img src='{html.escape(path.relative_to(out).as_posix())}' "
            f"alt='{html.escape(name)}'>"
        )
    if comparison.notes:
        parts.append("<h2>Notes</h2><ul>" + "".join(f"<li>{html.escape(n)}</li>" for n in comparison.notes) + "</ul>")
    parts.append("</body></html>")
    return "\n".join(parts)
