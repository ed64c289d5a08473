"""The paper's printed figures, for the report to set beside ours: Table 1 (with its CIs and the
full model's correlations from §4.2.1) and Table S1's per-level ABCS, from
``data/paper_figures.json`` (a transcription of the seed, as printed).

Table S1 needs two corrections to be read against the data (PAPER-METRICS §1, §4): its 20 values
are in alphabetical order of the levels, though its rows are labelled in the paper's order (8
basic levels, then the A/B pairs); and, re-aligned, its Launch_A and Launch_B are each other's,
the release's file swap (ENGINE-FIDELITY §3.2). :func:`abcs_per_level` applies both, so its
keys are the trial names of people's data.
"""

from __future__ import annotations

import json
from functools import cache
from pathlib import Path

from ..world.files import release_trial

FIGURES = Path(__file__).with_name("data") / "paper_figures.json"
# The paper's model rows and the names our run files, the published model files and the report use.
ALIASES = {
    "Full Model": ("ssup", "ssup_full", "full", "full model"),
    "Prior + Simulator": ("prior_sim", "ablations_pri_phys"),
    "Prior + Updating": ("prior_update", "ablations_pri_mem"),
    "Simulator + Updating": ("sim_update", "ablations_phys_mem"),
    "DQN + Updating": ("dqn", "altmod_dqn"),
    "Parameter Tuning": ("paramtune", "altmod_param_learn"),
    "Guessing": ("guessing",),
}
PAPER_LEVELS = (
    "Basic Bridge Catapult Chaining Falling_A Falling_B Gap Launch_A Launch_B Prevention_A Prevention_B SeeSaw "
    "Shafts_A Shafts_B Table_A Table_B Towers_A Towers_B Unbox Unsupport"
).split()


@cache
def _figures() -> dict:
    return json.loads(FIGURES.read_text())


def paper_model(name: str) -> str | None:
    """The paper's row for one of our model names (``ssup``, ``prior_sim``, a published file's
    stem, or one of those followed by ``_...``, as in ``guessing_runs``), or None."""
    key = name.lower()
    for row, names in ALIASES.items():
        if key == row.lower() or key in names or any(key.startswith(n + "_") for n in names):
            return row
    return None


def table1(row: str) -> dict[str, tuple[float, ...]]:
    """The paper's Table 1 row ``row`` (and the full model's r from §4.2.1): metric -> (value,) or
    (value, low, high)."""
    return {k: tuple(v) for k, v in _figures()["table1"].get(row, {}).items()}


def abcs_per_level(row: str) -> dict[str, float]:
    """Table S1's per-level ABCS of model ``row``, keyed by people's trial names (module note)."""
    values = _figures()["table_s1"].get(row)
    if values is None:
        return {}
    # Printed row i holds level i of the alphabetical order; then undo the Launch swap.
    return {release_trial(level): v for level, v in zip(PAPER_LEVELS, values, strict=True)}
