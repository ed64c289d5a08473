"""The metrics on small synthetic inputs whose values are computed by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from virtualtools.analysis.loading import Dataset
from virtualtools.analysis.metrics import abcs, auccess, compare, pearson_r, rmse
from virtualtools.analysis.outcomes import Conventions, GuessingOutcomes, SampleOutcomes


def test_identical_curves_have_zero_abcs():
    c = np.linspace(0.1, 0.9, 20)
    assert abcs(c, c) == 0.0


def test_abcs_normalisation():
    instant, never = np.ones(20), np.zeros(20)
    assert abcs(instant, never) == pytest.approx(20 / 21)  # the paper's /21 (A2)
    assert abcs(instant, never, divisor=20) == pytest.approx(1.0)  # --abcs-norm unit
    assert Conventions(abcs_norm="unit").abcs_divisor == 20
    with pytest.raises(ValueError, match="abcs_norm"):
        Conventions(abcs_norm="other")


def test_rmse_and_pearson():
    assert rmse([1, 2, 3], [1, 2, 3]) == 0.0
    assert rmse([0, 0], [3, 4]) == pytest.approx(math.sqrt(12.5))
    assert pearson_r([1, 2, 3], [2, 4, 6]) == pytest.approx(1.0)
    assert pearson_r([1, 2, 3], [3, 2, 1]) == pytest.approx(-1.0)
    assert math.isnan(pearson_r([1, 1, 1], [1, 2, 3]))


def test_auccess_known_cases():
    assert auccess(np.ones(100)) == pytest.approx(1.0)
    assert auccess(np.zeros(100)) == 0.0
    # Always solved at attempt 2: the weights w_k = log(k+1) - log(k) telescope.
    s = np.r_[0.0, np.ones(99)]
    assert auccess(s) == pytest.approx((math.log(101) - math.log(2)) / math.log(101))


def test_model_cap_rules():
    runs = SampleOutcomes.from_runs([1, 3, 11, 11])  # 11 = unsolved (M2, M3)
    assert runs.mean_attempts() == pytest.approx((1 + 3 + 10 + 10) / 4)
    assert runs.accuracy() == 0.5
    curve = runs.curve()
    assert curve[0] == 0.25 and curve[2] == 0.5 and curve[9] == 0.5 and curve[19] == 0.5  # flat after 10


def test_people_are_not_capped():
    people = SampleOutcomes.from_people([2, 12, 15], [True, True, False])  # H4, H5
    assert people.mean_attempts() == pytest.approx(29 / 3)
    assert people.accuracy() == pytest.approx(2 / 3)
    curve = people.curve()
    assert curve[1] == pytest.approx(1 / 3) and curve[10] == pytest.approx(1 / 3)
    assert curve[11] == pytest.approx(2 / 3)  # solved on placement 12 still rises the curve (A1)


def test_guessing_closed_form():
    g = GuessingOutcomes(0.5)
    assert g.mean_attempts() == pytest.approx(sum(0.5**k for k in range(11)))  # E[min(G, 11)] (G2)
    assert g.accuracy() == pytest.approx(1 - 0.5**10)
    assert g.curve()[19] == pytest.approx(1 - 0.5**20)  # not truncated at 10 (G3)
    capped = GuessingOutcomes(0.5, capped=True)
    assert capped.mean_attempts() == pytest.approx(sum(0.5**k for k in range(10)))
    assert capped.curve()[19] == pytest.approx(1 - 0.5**10)
    assert GuessingOutcomes(0.0).mean_attempts() == 11.0


def _data(name, outcomes):
    return Dataset(name, f"{name}.csv", outcomes)


def test_compare_by_hand():
    people = _data(
        "people",
        {
            "A": SampleOutcomes.from_people([1, 1], [True, True]),
            "B": SampleOutcomes.from_people([4, 6], [True, False]),
            "OnlyPeople": SampleOutcomes.from_people([1], [True]),
        },
    )
    model = _data("m", {"A": SampleOutcomes.from_runs([1, 1]), "B": SampleOutcomes.from_runs([11, 11])})
    t = compare(people, [model], replicates=0)
    assert t.levels == ["A", "B"]
    assert any("OnlyPeople" in n for n in t.notes)
    assert t.people.avg_attempts == pytest.approx((1 + 5) / 2)  # mean of per-level means (S2)
    m = t.model("m")
    assert m.avg_attempts == pytest.approx((1 + 10) / 2)
    assert m.accuracy == pytest.approx(0.5)
    assert m.attempt_rmse == pytest.approx(math.sqrt((0 + 25) / 2))
    assert m.accuracy_rmse == pytest.approx(math.sqrt((0 + 0.25) / 2))
    assert m.level("A").abcs == 0.0
    # B: people's curve is 0.5 from x = 4 on (17 values), the model's is 0 throughout.
    assert m.level("B").abcs == pytest.approx(17 * 0.5 / 21)
    assert m.total_abcs == pytest.approx(17 * 0.5 / 21)


def _random_case(seed=1):
    rng = np.random.default_rng(seed)
    people, model = {}, {}
    for lvl in "ABCDE":
        att = rng.integers(1, 15, 30)
        people[lvl] = SampleOutcomes.from_people(att, rng.random(30) < 0.8)
        model[lvl] = SampleOutcomes.from_runs(rng.integers(1, 12, 50))
    return _data("people", people), _data("m", model)


def test_bootstrap_ci_contains_estimate_and_is_seeded():
    people, model = _random_case()
    a = compare(people, [model], replicates=200, seed=7)
    b = compare(people, [model], replicates=200, seed=7)
    c = compare(people, [model], replicates=200, seed=8)
    row = a.model("m")
    for metric in ("avg_attempts", "accuracy", "attempt_rmse", "accuracy_rmse"):
        low, high = row.ci[metric]
        assert low <= getattr(row, metric) <= high, metric
        assert low < high
    low, high = a.people.ci["avg_attempts"]
    assert low <= a.people.avg_attempts <= high
    assert a.model("m").ci == b.model("m").ci and a.people.level_ci == b.people.level_ci
    assert a.model("m").ci != c.model("m").ci


def test_resampled_curves_equal_direct_curves_when_nothing_moves():
    out = SampleOutcomes.from_people([3, 3, 3], [True, True, True])
    att, acc, curves = out.resampled(np.random.default_rng(0), 5)
    assert (att == 3).all() and (acc == 1).all()
    assert np.allclose(curves, out.curve())
    mixed = SampleOutcomes.from_runs([2, 5, 11, 30])
    _, _, curves = mixed.resampled(np.random.default_rng(0), 400)
    assert np.allclose(curves.mean(axis=0), mixed.curve(), atol=0.05)


def test_guessing_is_not_resampled():
    people, _ = _random_case()
    guess = _data("guessing", {lvl: GuessingOutcomes(0.1) for lvl in "ABCDE"})
    row = compare(people, [guess], replicates=100, seed=0).model("guessing")
    assert row.ci["avg_attempts"][0] == pytest.approx(row.avg_attempts)
    assert row.ci["avg_attempts"][1] == pytest.approx(row.avg_attempts)
    assert row.ci["attempt_rmse"][0] < row.ci["attempt_rmse"][1]  # the people side still varies
