"""The bundled suite: coverage of concepts, pairs and goal types; certified solutions and
failures replay; guessing rates match a fresh coarse-grid computation; noisy robustness."""

from __future__ import annotations

import pytest

from virtualtools.levels import SUITE_DIR
from virtualtools.levels.batch import legal_mask, no_action_succeeds, simulate_batch
from virtualtools.levels.certify import JITTER, NOISY_SEEDS, RATE_RANGE, TEST_MIN, TEST_SEEDS
from virtualtools.levels.concept_designs import SUBCONCEPTS
from virtualtools.levels.grid_rate import grid
from virtualtools.world import Container, NoiseModel, simulate_many

FILES = sorted(SUITE_DIR.glob("*.json"))

CATEGORIES = {"direct launching", "indirect launching", "destroying structure", "maintaining structure", "tipping"}
COARSE_STEP = 60  # a subset of the stored 20-px grid (same 10-px offset)


def test_suite_size_concepts_pairs_and_goal_types(suite):
    assert len(suite) >= 30
    metas = {n: lv.extra["meta"] for n, lv in suite.items()}
    assert {m["category"] for m in metas.values()} == CATEGORIES
    pairs = {n: m["pair"] for n, m in metas.items() if m.get("pair")}
    assert all(pairs.get(other) == n for n, other in pairs.items()), "pairs must point at each other"
    assert len(pairs) // 2 >= 6
    covered = {c for m in metas.values() for c in m["subconcepts"]}
    assert covered == set(SUBCONCEPTS), f"concepts of §2.1 without a level: {set(SUBCONCEPTS) - covered}"
    assert all(m["subconcepts"] for m in metas.values())
    kinds = {lv.gcond.type for lv in suite.values()}
    assert {"SpecificInGoal", "ManyInGoal", "SpecificTouch"} <= kinds
    assert any(lv.gcond.obj == "PLACED" for lv in suite.values()), "a level whose target is the placed tool"
    moving = [
        n
        for n, lv in suite.items()
        if isinstance(lv.objects[lv.gcond.goal], Container) and lv.objects[lv.gcond.goal].is_dynamic()
    ]
    assert moving, "a level with a moving (dynamic) goal"


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_level_meta_difficulty_and_no_action(path, suite):
    lv = suite[path.stem]
    meta = lv.extra["meta"]
    assert meta["concept"] and meta["solutions"]
    assert RATE_RANGE[0] <= max(meta["guessing_rate"].values()) <= RATE_RANGE[1]
    for tool, (won, legal) in meta["guessing_counts"].items():
        assert meta["guessing_rate"][tool] == pytest.approx(won / legal, abs=1e-5)
        assert len(meta["guessing_hits"][tool]) == won
    assert not no_action_succeeds(lv)


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_certified_solutions_and_failures_replay(path, suite):
    lv = suite[path.stem]
    meta = lv.extra["meta"]
    sols = [(s["tool"], tuple(s["position"])) for s in meta["solutions"]]
    jittered = [(t, (x + dx, y + dy)) for t, (x, y) in sols for dx, dy in [(0, 0), *JITTER]]
    assert all(o.success for o in simulate_batch(lv, jittered)), "every certified solution succeeds, ±2 px"
    fails = [(f["tool"], tuple(f["position"])) for f in meta["failures"]]
    assert fails
    outs = simulate_batch(lv, fails)
    assert all(o.legal and not o.success for o in outs)


@pytest.mark.slow
@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_guessing_rate_matches_coarse_grid(path, suite):
    lv = suite[path.stem]
    meta = lv.extra["meta"]
    g = meta["guessing_grid"]
    coarse = grid(COARSE_STEP, g["offset"])
    for tool in lv.tool_order:
        legal = [p for p, ok in zip(coarse, legal_mask(lv, [(tool, p) for p in coarse]), strict=True) if ok]
        won = {p for p, o in zip(legal, simulate_batch(lv, [(tool, p) for p in legal]), strict=True) if o.success}
        stored = {tuple(p) for p in meta["guessing_hits"][tool]} & set(coarse)
        assert won == stored, f"{tool}: coarse-grid successes differ from the stored grid"
        rate = len(won) / len(legal) if legal else 0.0
        assert rate == pytest.approx(meta["guessing_rate"][tool], abs=0.1)


@pytest.mark.slow
def test_certified_solutions_hold_under_paper_noise_out_of_sample(suite):
    """The issue's rule (at least 60% of 20 noisy runs) on seeds the certification never used."""
    weak = []
    for name, lv in suite.items():
        meta = lv.extra["meta"]
        assert meta["noisy_model"]["seeds"] == [NOISY_SEEDS[0], NOISY_SEEDS[-1]]
        assert not set(TEST_SEEDS) & set(NOISY_SEEDS)
        for s in meta["solutions"]:
            outs = simulate_many(
                lv, [(s["tool"], s["position"])] * len(TEST_SEEDS), NoiseModel.paper(), list(TEST_SEEDS)
            )
            rate = sum(o.success for o in outs) / len(TEST_SEEDS)
            if rate < TEST_MIN:
                weak.append((name, s["tool"], rate))
    assert not weak, f"certified solutions below {TEST_MIN:.0%} under noise on seeds {TEST_SEEDS[0]}..: {weak}"
