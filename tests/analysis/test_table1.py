"""Table 1 of the paper, recomputed from the published files (PAPER-METRICS.md §2)."""

from __future__ import annotations

import pytest

from virtualtools.analysis.loading import read_people, read_runs
from virtualtools.analysis.metrics import compare
from virtualtools.analysis.outcomes import Conventions

pytestmark = pytest.mark.fidelity

# Printed in Table 1: avg attempts, attempt RMSE, accuracy, accuracy RMSE, total ABCS.
PAPER = {
    "ssup_full": (4.24, 1.86, 0.77, 0.135, 2.21),
    "ablations_pri_phys": (5.38, 2.31, 0.69, 0.271, 3.78),
    "ablations_pri_mem": (5.23, 2.29, 0.59, 0.328, 4.37),
    "ablations_phys_mem": (5.55, 2.45, 0.61, 0.305, 4.05),
    "altmod_dqn": (7.52, 3.89, 0.34, 0.544, 7.95),
    "altmod_param_learn": (5.70, 2.39, 0.65, 0.293, 3.88),
    "guessing": (8.88, 4.91, 0.32, 0.552, 8.04),
}
COLUMNS = ("avg_attempts", "attempt_rmse", "accuracy", "accuracy_rmse", "total_abcs")
DIGITS = (2, 2, 2, 3, 2)
# PAPER-METRICS §5: the two cells that differ in the last printed digit, with our value.
KNOWN_DIFFERENCES = {("ablations_phys_mem", "total_abcs"): 4.0447, ("altmod_param_learn", "total_abcs"): 3.8746}


@pytest.fixture(scope="module")
def table(tool_games):
    data = tool_games / "data" / "original_levels"
    people = read_people(data / "humans" / "FullGameSuccessData.csv")
    models = [read_runs(data / "models" / f"{name}.csv", name) for name in PAPER if name != "guessing"]
    models.append(read_runs(data / "models" / "guessing_stats.csv", "guessing"))
    return compare(people, models, replicates=2000, seed=0)


@pytest.mark.parametrize("model", list(PAPER))
def test_model_row_matches_the_paper(table, model):
    row = table.model(model)
    for column, digits, printed in zip(COLUMNS, DIGITS, PAPER[model], strict=True):
        ours = getattr(row, column)
        if (model, column) in KNOWN_DIFFERENCES:
            assert ours == pytest.approx(KNOWN_DIFFERENCES[model, column], abs=1e-4)
            assert abs(ours - printed) < 0.01
        else:
            assert round(ours, digits) == pytest.approx(printed), f"{model} {column}: {ours:.4f} vs {printed}"


def test_twenty_levels_without_fridgemagnet(table):
    assert len(table.levels) == 20 and "FridgeMagnet" not in table.levels
    assert "Unsupport" in table.levels  # guessing's 'UnSupport' is matched to the people's spelling


def test_full_model_correlations(table):
    full = table.model("ssup_full")
    assert round(full.r_attempts, 2) == 0.71
    assert round(full.r_accuracy, 2) == 0.86


def test_people_row(table):
    # 4.455 sits at the centre of the paper's CI [4.25, 4.66]; the paper prints 4.48 (§5).
    assert table.people.avg_attempts == pytest.approx(4.455, abs=5e-4)
    assert table.people.accuracy == pytest.approx(0.8154, abs=5e-4)
    low, high = table.people.ci["avg_attempts"]
    assert low == pytest.approx(4.25, abs=0.03) and high == pytest.approx(4.66, abs=0.03)


def test_bootstrap_cis_match_the_paper_up_to_monte_carlo_noise(table):
    full = table.model("ssup_full")
    assert full.ci["avg_attempts"] == pytest.approx((4.17, 4.32), abs=0.02)
    assert full.ci["attempt_rmse"] == pytest.approx((1.66, 2.17), abs=0.04)
    assert table.model("altmod_dqn").ci["accuracy_rmse"] == pytest.approx((0.527, 0.566), abs=0.01)
    for row in table.models:
        low, high = row.ci["attempt_rmse"]
        assert low <= row.attempt_rmse <= high


def test_table_s1_full_model_per_level(table):
    # Table S1 re-aligned alphabetically with Launch_A/B swapped back (PAPER-METRICS §4).
    s1 = {
        "Basic": 0.063,
        "Bridge": 0.045,
        "Catapult": 0.057,
        "Chaining": 0.340,
        "Falling_A": 0.261,
        "Falling_B": 0.097,
        "Gap": 0.099,
        "Launch_A": 0.121,
        "Launch_B": 0.137,
        "Prevention_A": 0.250,
        "Prevention_B": 0.114,
        "SeeSaw": 0.052,
        "Shafts_A": 0.029,
        "Table_A": 0.016,
        "Table_B": 0.147,
        "Towers_A": 0.154,
        "Towers_B": 0.135,
        "Unbox": 0.033,
        "Unsupport": 0.030,
    }
    full = table.model("ssup_full")
    for level, printed in s1.items():
        assert round(full.level(level).abcs, 3) == pytest.approx(printed), level
    assert full.level("Shafts_B").abcs == pytest.approx(0.032, abs=5e-4)  # the paper: 0.034 (§5)


def test_strict_time_limit_variant(tool_games):
    data = tool_games / "data" / "original_levels"
    strict = Conventions(strict_time_limit=True)
    people = read_people(data / "humans" / "FullGameSuccessData.csv", strict)
    models = [read_runs(data / "models" / "ssup_full.csv"), read_runs(data / "models" / "altmod_dqn.csv")]
    table = compare(people, models, conventions=strict, replicates=0)
    assert table.people.accuracy == pytest.approx(0.8143, abs=5e-4)
    assert table.model("altmod_dqn").accuracy_rmse == pytest.approx(0.542, abs=5e-4)
    assert table.model("ssup_full").total_abcs == pytest.approx(2.230, abs=5e-4)


def test_guessing_scored_like_a_model(tool_games):
    data = tool_games / "data" / "original_levels"
    people = read_people(data / "humans" / "FullGameSuccessData.csv")
    guess = read_runs(data / "models" / "guessing_stats.csv", "guessing")
    full = read_runs(data / "models" / "ssup_full.csv")  # it fixes the 20 levels (guessing has FridgeMagnet too)
    table = compare(people, [full, guess], conventions=Conventions(guessing_capped=True), replicates=0)
    assert table.model("guessing").avg_attempts == pytest.approx(8.20, abs=5e-3)
    assert table.model("guessing").total_abcs == pytest.approx(8.72, abs=5e-3)
