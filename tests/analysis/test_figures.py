"""Figures, sensitivity and the level-file mapping, on synthetic data (quick) and published files."""

from __future__ import annotations

import json

import matplotlib.image as mpimg
import numpy as np
import pandas as pd
import pytest

from virtualtools.analysis import figures
from virtualtools.analysis.loading import DataError, Dataset, read_people, read_runs
from virtualtools.analysis.metrics import compare
from virtualtools.analysis.outcomes import SampleOutcomes
from virtualtools.analysis.placement_maps import PUBLISHED_LAUNCH_SWAP, level_files, load_levels
from virtualtools.analysis.sensitivity import sensitivity
from virtualtools.world import Level


def _comparison():
    rng = np.random.default_rng(3)
    people = Dataset(
        "people",
        "p.csv",
        {lvl: SampleOutcomes.from_people(rng.integers(1, 12, 20), rng.random(20) < 0.8) for lvl in ("A", "B", "C")},
    )
    models = [
        Dataset(n, f"{n}.csv", {lvl: SampleOutcomes.from_runs(rng.integers(1, 12, 40)) for lvl in "ABC"})
        for n in ("m1", "m2")
    ]
    return people, models, compare(people, models, replicates=50, seed=0)


@pytest.mark.parametrize("make", [figures.attempts_scatter, figures.accuracy_scatter, figures.cumulative_curves])
def test_comparison_figures_have_a_panel_per_model_or_level(tmp_path, make):
    _, _, table = _comparison()
    fig = make(table)
    visible = [ax for ax in fig.axes if ax.get_visible()]
    assert len(visible) == (3 if make is figures.cumulative_curves else 2)
    path = figures.save(fig, tmp_path / "fig.png")
    assert mpimg.imread(path).shape[2] in (3, 4)


def test_cumulative_curve_panel_plots_the_curves():
    _, _, table = _comparison()
    ax = figures.cumulative_curves(table, ["m1"]).axes[0]
    people_line = ax.get_lines()[0]
    assert np.allclose(people_line.get_ydata()[1:], table.people.level("A").curve)


def test_sensitivity_plot_and_values(tmp_path):
    people, models, _ = _comparison()
    res = sensitivity({0.5: models[0], 1.0: models[1]}, people, parameter="eps", default=1.0, replicates=50)
    assert res.values == [0.5, 1.0]
    for point, model in zip(res.points, models, strict=True):
        assert point.total_abcs == pytest.approx(compare(people, [model], replicates=0).models[0].total_abcs)
        assert point.ci[0] <= point.ci[1]
    fig = figures.sensitivity_plot(res)
    assert fig.axes[0].get_xlabel() == "eps"
    figures.save(fig, tmp_path / "s2.png")


def _level_json(path, colour="black"):
    level = {
        "world": {
            "objects": {
                "Floor": {
                    "type": "Poly",
                    "color": colour,
                    "density": 0,
                    "vertices": [[0, 0], [0, 10], [600, 10], [600, 0]],
                }
            }
        },
        "tools": {"obj1": [[[-5, -5], [-5, 5], [5, 5], [5, -5]]]},
    }
    path.write_text(json.dumps(level))


def test_level_files_apply_the_published_launch_swap(tmp_path):
    (tmp_path / "Original").mkdir()
    for name in ("Launch_A", "Launch_B", "Basic"):
        _level_json(tmp_path / "Original" / f"{name}.json")
    files = level_files([tmp_path])
    assert files["Launch_A"].name == "Launch_B.json" and files["Launch_B"].name == "Launch_A.json"
    assert files["Basic"].name == "Basic.json"
    assert level_files([tmp_path], aliases={})["Launch_A"].name == "Launch_A.json"
    assert level_files([tmp_path], overrides={"Basic": tmp_path / "x.json"})["Basic"].name == "x.json"
    assert PUBLISHED_LAUNCH_SWAP == {"Launch_A": "Launch_B", "Launch_B": "Launch_A"}
    with pytest.raises(DataError, match="no level file for trial.*Gap"):
        load_levels(files, ["Basic", "Gap"])
    with pytest.raises(DataError, match="absent: no such file or folder"):
        level_files([tmp_path / "absent"])


def test_placement_maps_draw_people_and_model(tmp_path):
    _level_json(tmp_path / "Basic.json")
    level = load_levels(level_files([tmp_path]), ["Basic"])
    assert isinstance(level["Basic"], Level)
    rows = pd.DataFrame(
        {
            "level": "Basic",
            "unit": range(30),
            "attempt": 1,
            "tool": "obj1",
            "x": np.linspace(100, 500, 30),
            "y": np.linspace(100, 500, 30) % 200 + 100,
            "first": True,
            "solving": [i % 2 == 0 for i in range(30)],
        }
    )
    people = Dataset("people", "p.csv", {}, rows)
    model = Dataset("m", "m.csv", {}, rows)
    fig = figures.placement_maps(people, model, level)
    assert len([a for a in fig.axes if a.get_title()]) == 2  # first and solving rows, one level
    figures.save(fig, tmp_path / "maps.png")
    with pytest.raises(ValueError, match="which"):
        figures.placement_maps(people, model, level, which=("last",))


@pytest.mark.fidelity
def test_placement_maps_from_published_files(tool_games, tmp_path):
    data = tool_games / "data" / "original_levels"
    people = read_people(data / "humans" / "FullGameSuccessData.csv")
    model = read_runs(data / "models" / "ssup_full.csv")
    levels = load_levels(level_files([tool_games / "levels"]), ["Catapult", "Launch_A"])
    fig = figures.placement_maps(people, model, levels)
    first = people.placements[(people.placements["level"] == "Catapult") & people.placements["first"]]
    assert len(first) == 94  # every participant played Catapult once
    figures.save(fig, tmp_path / "maps.png")


def test_package_exports_sensitivity_function():
    import virtualtools.analysis as analysis

    people, models, _ = _comparison()
    res = analysis.sensitivity({"a": models[0]}, people, replicates=0)
    assert res.points[0].total_abcs == pytest.approx(compare(people, [models[0]], replicates=0).models[0].total_abcs)
