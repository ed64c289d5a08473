"""Regenerate the PNGs in this folder from the published tool-games files.

Run from the repository root: ``.venv/bin/python docs/figures/make_figures.py``
(reads ``../shared/tool-games``; nothing is copied from it).
"""

from __future__ import annotations

from pathlib import Path

from virtualtools.analysis import figures
from virtualtools.analysis.loading import align_levels, read_people, read_runs
from virtualtools.analysis.metrics import compare
from virtualtools.analysis.placement_maps import level_files, load_levels
from virtualtools.analysis.sensitivity import sensitivity
from virtualtools.render import render_level

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / ".." / "shared" / "tool-games"
OUT = Path(__file__).resolve().parent
MODELS = {"SSUP": "ssup_full", "Prior+Simulator": "ablations_pri_phys", "Prior+Updating": "ablations_pri_mem",
          "Simulator+Updating": "ablations_phys_mem", "DQN+Updating": "altmod_dqn",
          "Parameter tuning": "altmod_param_learn", "Guessing": "guessing_stats"}


def main() -> None:
    runs = DATA / "data" / "original_levels" / "models"
    people = read_people(DATA / "data" / "original_levels" / "humans" / "FullGameSuccessData.csv")
    models = [read_runs(runs / f"{stem}.csv", name) for name, stem in MODELS.items()]
    table = compare(people, models, replicates=2000, seed=0)
    figures.save(figures.attempts_scatter(table), OUT / "fig5_attempts.png")
    figures.save(figures.accuracy_scatter(table), OUT / "fig6_accuracy.png")
    figures.save(figures.cumulative_curves(table, ["SSUP"]), OUT / "fig8_curves_ssup.png")
    figures.save(figures.cumulative_curves(table, [n for n in MODELS if n != "SSUP"]), OUT / "fig8_curves_others.png")
    files = level_files([DATA / "levels"])  # applies the published Launch_A/B swap
    shown = ["Catapult", "Launch_A", "Prevention_A", "Falling_A"]
    levels = load_levels(files, shown)
    figures.save(figures.placement_maps(people, align_levels(people, models[0]), levels), OUT / "fig7_placements.png")
    switch = {"no prior": runs / "ablations_phys_mem.csv", "no simulator": runs / "ablations_pri_mem.csv",
              "no updating": runs / "ablations_pri_phys.csv", "full": runs / "ssup_full.csv"}
    res = sensitivity(switch, people, parameter="SSUP component removed (ablations as a switch)", default="full")
    figures.save(figures.sensitivity_plot(res), OUT / "figS2_sensitivity.png")
    render_level(load_levels(files, ["Chaining"])["Chaining"], OUT / "level_chaining.png", size=300, title="Chaining")


if __name__ == "__main__":
    main()
