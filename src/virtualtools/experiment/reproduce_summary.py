"""``REPRODUCE.md``: what a reproduction played, how long each model took, Table 1 beside the
paper's printed values, and whether section 5's ordering of the models holds."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ..analysis import paper
from ..analysis.report import paper_rows, table1_rows
from .reproduce_plan import LABELS, MODELS, Outcome, Plan


@dataclass(frozen=True)
class Check:
    """One of section 5's statements about the models, and whether our rows bear it out."""

    claim: str
    holds: bool | None  # None: a model it needs was not played
    detail: str


def _score(comparison: Any, name: str) -> Any:
    return next((s for s in comparison.rows if s.name == name), None)


def _abcs(s: Any) -> str:
    lo, hi = s.ci.get("total_abcs", (math.nan, math.nan))
    ci = f" [{lo:.2f}, {hi:.2f}]" if math.isfinite(lo) and math.isfinite(hi) else ""
    return f"{s.total_abcs:.2f}{ci}"


def _overlap(a: Any, b: Any) -> bool:
    la, ha = a.ci.get("total_abcs", (a.total_abcs, a.total_abcs))
    lb, hb = b.ci.get("total_abcs", (b.total_abcs, b.total_abcs))
    return la <= hb and lb <= ha


def section5_checks(comparison: Any) -> list[Check]:
    """Section 5's ordering on total ABCS (lower is closer to people): SSUP best; parameter
    tuning "roughly equivalent" to Prior + Simulator (their CIs overlap); DQN + Updating the
    worst model, yet better than guessing."""
    s = {m: _score(comparison, m) for m in MODELS}
    models = [m for m in MODELS if m != "guessing" and s[m] is not None]
    out = []
    if s["ssup"] is not None and len(models) > 1:
        best = min(models, key=lambda m: s[m].total_abcs)
        out.append(
            Check(
                "SSUP is the best model (lowest total ABCS)",
                best == "ssup",
                f"SSUP {_abcs(s['ssup'])}; best {LABELS[best]} {_abcs(s[best])}",
            )
        )
    else:
        out.append(Check("SSUP is the best model (lowest total ABCS)", None, "not all models played"))
    if s["paramtune"] is not None and s["prior_sim"] is not None:
        out.append(
            Check(
                "Parameter tuning is roughly equivalent to Prior + Simulator (their CIs overlap)",
                _overlap(s["paramtune"], s["prior_sim"]),
                f"parameter tuning {_abcs(s['paramtune'])}; Prior + Simulator {_abcs(s['prior_sim'])}",
            )
        )
    else:
        out.append(Check("Parameter tuning is roughly equivalent to Prior + Simulator", None, "not played"))
    if s["dqn"] is not None and s["guessing"] is not None and len(models) > 1:
        worst = max(models, key=lambda m: s[m].total_abcs)
        above = s["dqn"].total_abcs < s["guessing"].total_abcs
        out.append(
            Check(
                "DQN + Updating is the worst model, and better than guessing",
                worst == "dqn" and above,
                f"DQN + Updating {_abcs(s['dqn'])}; worst {LABELS[worst]} {_abcs(s[worst])}; "
                f"guessing {_abcs(s['guessing'])}",
            )
        )
    else:
        out.append(Check("DQN + Updating is the worst model, and better than guessing", None, "not played"))
    return out


BESIDE = (("avg_attempts", "avg attempts", 2), ("accuracy", "accuracy", 2), ("total_abcs", "total ABCS", 2))


def beside_paper(comparison: Any) -> tuple[list[str], list[list[str]]]:
    """Every row beside the paper's printed Table 1 row it stands for (``analysis.paper``), on
    any levels: off the paper's 20 the paper's figures are still its 20 levels'."""
    header = ["row", "the paper's row"] + [f"{t}: ours / paper" for _, t, _ in BESIDE]
    rows = []
    for s in comparison.rows:
        row = "Human" if s is comparison.people else paper.paper_model(s.name)
        printed = paper.table1(row) if row else {}
        cells = [s.name, row or "-"]
        for key, _, d in BESIDE:
            ours, theirs = getattr(s, key), printed.get(key)
            left = "-" if isinstance(ours, float) and math.isnan(ours) else f"{ours:.{d}f}"
            cells.append(f"{left} / {theirs[0]:.{d}f}" if theirs else f"{left} / -")
        rows.append(cells)
    return header, rows


def _table(header: list[str], rows: list[list[str]]) -> list[str]:
    return ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)] + ["| " + " | ".join(r) + " |" for r in rows]


def _minutes(seconds: float | None) -> str:
    return "-" if seconds is None else f"{seconds / 60:.1f} min"


def summary_markdown(result: Outcome, plan: Plan, command: str = "") -> str:
    """The summary's text (written to ``OUT/REPRODUCE.md``)."""
    comparison = result.report.comparison
    lines = [f"# vtools reproduce, tier {plan.tier}", ""]
    if command:
        lines += ["    " + command, ""]
    n_levels = len(comparison.levels)
    lines += [f"{n_levels} levels, seed {plan.seed}, {plan.replicates} bootstrap replicates.", ""]
    rows = []
    for m in plan.models:
        if m == "guessing":
            rows.append([LABELS[m], f"exact, {plan.guessing_step} px grid", "-", _minutes(result.seconds.get(m))])
            if plan.guessing_runs:
                rows.append(
                    [
                        "Guessing, sampled runs",
                        str(plan.guessing_runs),
                        str(result.played.get("guessing_runs", 0)),
                        _minutes(result.seconds.get("guessing_runs")),
                    ]
                )
            continue
        rows.append([LABELS[m], str(plan.runs[m]), str(result.played.get(m, 0)), _minutes(result.seconds.get(m))])
        if m == "dqn":
            t = plan.dqn
            what = f"{t.steps} instances, {t.train_levels} + {t.val_levels} levels per template"
            rows.append(["DQN training", what, "-", _minutes(result.seconds.get("dqn_training"))])
    total = sum(result.seconds.values())
    lines += _table(["model", "runs per level", "runs played now", "wall time (all sessions)"], rows)
    lines += ["", f"Wall time in all: {_minutes(total)} (report included).", ""]
    lines += ["## Table 1", ""] + _table(*table1_rows(comparison)) + [""]
    lines += ["## Table 1 beside the paper's printed values", ""]
    if paper_rows(comparison) is None:
        lines += [f"(These are {n_levels} levels, not the paper's 20: its figures are over its 20 levels.)", ""]
    lines += _table(*beside_paper(comparison)) + [""]
    lines += ["## Section 5's ordering", ""]
    for c in section5_checks(comparison):
        verdict = {True: "holds", False: "does not hold", None: "not checked"}[c.holds]
        lines.append(f"- {c.claim}: **{verdict}** ({c.detail}).")
    lines += ["", f"The full report: `{(result.report.markdown).relative_to(result.out).as_posix()}`.", ""]
    return "\n".join(lines)


def write_summary(result: Outcome, plan: Plan, command: str = "") -> None:
    """Write ``OUT/REPRODUCE.md``."""
    result.summary.write_text(summary_markdown(result, plan, command))
