"""vtools fit on a cheap objective: two bundled levels, people made of the model's own runs, a
few runs per level. A search killed with SIGKILL and resumed ends as an uninterrupted one; the
executor does not change it; a changed plan is refused."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from virtualtools.experiment.fit import FitError, Search, check_fidelities, parse_params, people_from_runs
from virtualtools.experiment.runner import load_levels, run_sweep
from virtualtools.levels import SUITE_DIR

LEVELS = [SUITE_DIR / "Bridge_A.json", SUITE_DIR / "Nudge_A.json"]
BASE = {"n_init": 1, "n_sims": 1, "n_iters": 2}  # a cheap SSUP: a run takes well under a second
VTOOLS = Path(sys.executable).with_name("vtools")


@pytest.fixture(scope="module")
def people(tmp_path_factory) -> Path:
    """People's file made of 6 runs per level of the cheap SSUP with threshold 0.5 (seed 1)."""
    d = tmp_path_factory.mktemp("people")
    run_sweep("ssup", load_levels(LEVELS), 6, d / "truth.csv", config={**BASE, "threshold": 0.5}, seed=1)
    return people_from_runs(d / "truth.csv", d / "people.csv")


def fit_cmd(out: Path, people: Path, *extra: str) -> list[str]:
    (out.parent / "base.json").write_text(json.dumps(BASE))
    levels = [w for p in LEVELS for w in ("--levels", str(p))]
    return [str(VTOOLS), "fit", *levels, "--humans", str(people), "--out", str(out), "--params", "threshold,epsilon",
            "--budget", "6", "--fidelities", "2,4", "--eta", "2", "--config", str(out.parent / "base.json"), *extra]  # fmt: skip


def test_parameters_and_fidelities_are_checked(people, tmp_path):
    assert parse_params(None)[:3] == ["n_init", "n_sims", "n_iters"] and parse_params("epsilon, threshold") == [
        "epsilon",
        "threshold",
    ]
    with pytest.raises(FitError, match=r"unknown parameter\(s\) \['tau'\]"):
        parse_params("tau,epsilon")
    with pytest.raises(FitError, match="increasing"):
        check_fidelities([8, 8])
    with pytest.raises(FitError, match="both fitted and fixed"):
        Search("ssup", load_levels(LEVELS), people, tmp_path, params=["n_init"], base=BASE)
    with pytest.raises(FitError, match="fits ssup"):
        Search("guessing", load_levels(LEVELS), people, tmp_path, params=["epsilon"])
    with pytest.raises(FitError, match="the start is one of fitted, defaults or a configuration file, got 'best'"):
        Search("ssup", load_levels(LEVELS), people, tmp_path, params=["epsilon"], start="best")


def test_a_search_starts_from_the_fitted_values_or_their_unfitted_defaults(people, tmp_path):
    from virtualtools.agents import AgentError
    from virtualtools.agents.ssup import SSUPConfig

    levels = load_levels(LEVELS)
    fitted, unfitted = SSUPConfig.fitted(), SSUPConfig()
    assert fitted.epsilon != unfitted.epsilon  # else this test shows nothing
    s = Search("ssup", levels, people, tmp_path, params=["epsilon", "threshold"], base=BASE)
    assert s.start == {"epsilon": fitted.epsilon, "threshold": fitted.threshold}
    d = Search("ssup", levels, people, tmp_path, params=["epsilon", "threshold"], base=BASE, start="defaults")
    assert d.start == {"epsilon": unfitted.epsilon, "threshold": unfitted.threshold}
    assert d.on(levels[:1], tmp_path / "fold").start == d.start  # a fold's search starts where its parent does
    # From another search's fitted.json (its other parameters ignored), or a flat table.
    other = tmp_path / "fitted.json"
    other.write_text(json.dumps({"parameters": {"epsilon": 0.45, "n_sims": 7}, "fit": {}}))
    f = Search("ssup", levels, people, tmp_path, params=["epsilon", "threshold"], base=BASE, start=other)
    assert f.start == {"epsilon": 0.45, "threshold": fitted.threshold}
    (tmp_path / "flat.json").write_text(json.dumps({"threshold": 0.55}))
    g = Search("ssup", levels, people, tmp_path, params=["threshold"], base=BASE, start=tmp_path / "flat.json")
    assert g.start == {"threshold": 0.55}
    (tmp_path / "bad.json").write_text(json.dumps({"threshold": "high"}))
    with pytest.raises(AgentError, match="SSUPConfig.threshold must be of type float, got 'high'"):
        Search("ssup", levels, people, tmp_path, params=["threshold"], base=BASE, start=tmp_path / "bad.json")


@pytest.mark.slow
def test_a_killed_search_resumes_to_the_uninterrupted_result_on_any_executor(people, tmp_path):
    whole = tmp_path / "whole" / "out"
    whole.parent.mkdir()
    r = subprocess.run(fit_cmd(whole, people), capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    assert " fit: 6/6 candidates finished; best " in r.stderr  # without a terminal: a line per candidate
    expected = pd.read_csv(whole / "search.csv")
    assert len(expected) == 6 and set(expected["state"]) == {"complete", "pruned"}
    fitted = json.loads((whole / "fitted.json").read_text())
    assert fitted["parameters"]["n_init"] == 1 and 0.3 <= fitted["parameters"]["threshold"] <= 1.0
    assert set(json.loads((whole / "noise.json").read_text())) <= {"2", "4"} and (whole / "search.png").is_file()

    killed = tmp_path / "killed" / "out"
    killed.parent.mkdir()
    proc = subprocess.Popen(fit_cmd(killed, people), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)  # fmt: skip
    deadline = time.monotonic() + 300
    while not (killed / "trials" / "t0003.csv").exists():  # the fourth candidate has begun to play
        assert proc.poll() is None and time.monotonic() < deadline, "the search ended before it could be killed"
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not (killed / "search.csv").exists()
    again = subprocess.run(fit_cmd(killed, people), capture_output=True, text=True, timeout=600)
    assert again.returncode == 1 and "--resume" in again.stderr  # a second start without --resume is refused
    resumed = subprocess.run(fit_cmd(killed, people, "--resume"), capture_output=True, text=True, timeout=600)
    assert resumed.returncode == 0, resumed.stderr
    pd.testing.assert_frame_equal(pd.read_csv(killed / "search.csv"), expected)

    pooled = tmp_path / "pooled" / "out"
    pooled.parent.mkdir()
    r = subprocess.run(fit_cmd(pooled, people, "--executor", "2"), capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    pd.testing.assert_frame_equal(pd.read_csv(pooled / "search.csv"), expected)

    changed = subprocess.run([*fit_cmd(whole, people, "--resume"), "--seed", "3"], capture_output=True, text=True)
    assert changed.returncode == 1 and "cannot resume a different search (differs in ['seed']" in changed.stderr


@pytest.mark.slow
def test_the_sensitivity_around_the_optimum_reuses_its_runs_and_covers_every_choice(people, tmp_path):
    out = tmp_path / "s" / "out"
    out.parent.mkdir()
    cmd = fit_cmd(out, people, "--sensitivity-points", "3")
    cmd[cmd.index("threshold,epsilon")] = "threshold,retry_counterfactuals"
    cmd[cmd.index("--budget") + 1] = "4"
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr
    search = pd.read_csv(out / "search.csv")
    fitted = json.loads((out / "fitted.json").read_text())
    best = search.loc[search["trial"] == fitted["fit"]["chosen"]["trial"]].iloc[0]
    sens = pd.read_csv(out / "sensitivity.csv")
    assert set(sens["parameter"]) == {"threshold", "retry_counterfactuals"} and set(sens["runs"]) == {2}
    assert sorted(sens.loc[sens["parameter"] == "retry_counterfactuals", "value"].astype(str)) == ["False", "True"]
    thr = sens[sens["parameter"] == "threshold"]
    assert {0.3, 1.0} <= set(thr["value"].astype(float)) and thr["optimum"].sum() == 1
    assert float(thr.loc[thr["optimum"], "value"].iloc[0]) == fitted["parameters"]["threshold"]
    # The optimum's runs are the chosen candidate's first two, copied: its score is the search's at 2 runs,
    # and a replay of its configuration plays the same runs (common random numbers).
    for param in ("threshold", "retry_counterfactuals"):
        at = sens[(sens["parameter"] == param) & sens["optimum"]].iloc[0]
        assert at["total_abcs"] == pytest.approx(best["total_abcs_2"], abs=1e-12)
        assert at["ci_low"] <= at["total_abcs"] <= at["ci_high"]
    value = fitted["parameters"]["threshold"]
    copied = pd.read_csv(out / "sensitivity" / "threshold" / f"threshold={value}.csv")
    config = {**BASE, "threshold": value, "retry_counterfactuals": fitted["parameters"]["retry_counterfactuals"]}
    run_sweep("ssup", load_levels(LEVELS), 2, tmp_path / "replay.csv", config=config, seed=0)
    pd.testing.assert_frame_equal(copied, pd.read_csv(tmp_path / "replay.csv"))
    assert (out / "sensitivity.png").is_file()


@pytest.mark.slow
def test_cross_validation_scores_each_level_by_the_fit_that_did_not_see_it(people, tmp_path):
    from virtualtools.agents.ssup import SSUPConfig

    out = tmp_path / "cv" / "out"
    out.parent.mkdir()
    cmd = [*fit_cmd(out, people, "--cv", "2"), "--budget", "3"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr
    table = pd.read_csv(out / "cv.csv")
    summary = json.loads((out / "cv.json").read_text())
    assert sorted(table["level"]) == ["Bridge_A", "Nudge_A"] and sorted(table["fold"]) == [0, 1]
    assert summary["heldout_total_abcs"] == pytest.approx(table["heldout_abcs"].sum())
    for fold in summary["per_fold"]:
        (level,) = fold["test_levels"]
        sub = out / "cv" / f"fold{fold['fold']}"
        other = next(t for t in ("Bridge_A", "Nudge_A") if t != level)
        plan = json.loads((sub / "plan.json").read_text())
        assert plan["levels"].keys() == {other}  # fitted without it
        # ... and started from the unfitted defaults, not from values fitted on every level.
        assert plan["start"] == {"threshold": SSUPConfig().threshold, "epsilon": SSUPConfig().epsilon}
        held_file = out / fold["heldout_runs"]
        assert held_file == sub / "heldout" / f"t{fold['chosen_candidate']:04d}.csv"
        held = pd.read_csv(held_file)
        assert set(held["Trial"]) == {level} and held["Idx"].max() == 3  # the highest fidelity's 4 runs
        assert held.groupby("Idx")["Tool"].size().ge(1).all()
        # Its held-out score is its level's ABCS from the held-out runs, recomputed here.
        mine = [lv for lv in load_levels(LEVELS) if lv[0] == level]
        s = Search("ssup", mine, people, tmp_path / "x", params=["threshold"], base=BASE)
        row = s.score(held_file, 4)
        assert table.set_index("level").loc[level, "heldout_abcs"] == pytest.approx(row.level(level).abcs)
        assert fold["test_total_abcs"] == pytest.approx(row.level(level).abcs)
    again = subprocess.run([*cmd, "--resume"], capture_output=True, text=True, timeout=900)
    assert again.returncode == 0, again.stderr
    pd.testing.assert_frame_equal(pd.read_csv(out / "cv.csv"), table)
    bad = subprocess.run([*fit_cmd(tmp_path / "bad", people, "--cv", "3")], capture_output=True, text=True)
    assert bad.returncode == 1 and "--cv is a number of folds from 2 to the number of levels (2)" in bad.stderr


@pytest.mark.slow
def test_a_cross_validation_given_a_larger_budget_scores_each_folds_new_choice(people, tmp_path):
    """Resumed with a larger --budget, each fold's search goes on; a fold that now chooses another
    candidate plays that one's held-out runs into its own file (the old choice's is another sweep)."""
    out = tmp_path / "g" / "out"
    out.parent.mkdir()
    # The start, the only candidate of a budget of 1, is a poor one on fold 1's training level: act on
    # a low imagined reward and never propose from the policy (T 0.3, epsilon 1).
    (tmp_path / "poor.json").write_text(json.dumps({"threshold": 0.3, "epsilon": 1.0}))
    cmd = [*fit_cmd(out, people, "--cv", "2", "--start", str(tmp_path / "poor.json"))]
    first = subprocess.run([*cmd, "--budget", "1"], capture_output=True, text=True, timeout=900)
    assert first.returncode == 0, first.stderr
    before = json.loads((out / "cv.json").read_text())
    assert [f["chosen_candidate"] for f in before["per_fold"]] == [0, 0]
    more = subprocess.run([*cmd, "--budget", "6", "--resume"], capture_output=True, text=True, timeout=900)
    assert more.returncode == 0, more.stderr
    after = json.loads((out / "cv.json").read_text())
    moved = [f for f in after["per_fold"] if f["chosen_candidate"] != 0]
    assert moved, "no fold chose another candidate: the check needs a poorer start"
    table = pd.read_csv(out / "cv.csv").set_index("level")
    for fold in after["per_fold"]:
        sub = out / "cv" / f"fold{fold['fold']}"
        assert len(pd.read_csv(sub / "search.csv")) >= 6
        held_file = out / fold["heldout_runs"]
        assert held_file == sub / "heldout" / f"t{fold['chosen_candidate']:04d}.csv"
        (level,) = fold["test_levels"]
        mine = [lv for lv in load_levels(LEVELS) if lv[0] == level]
        s = Search("ssup", mine, people, tmp_path / "x", params=["threshold"], base=BASE)
        assert table.loc[level, "heldout_abcs"] == pytest.approx(s.score(held_file, 4).level(level).abcs)
    for fold in moved:  # the first choice's held-out runs are kept beside the new one's
        assert (out / "cv" / f"fold{fold['fold']}" / "heldout" / "t0000.csv").is_file()


@pytest.mark.slow
def test_the_ablations_play_the_fitted_optimum_with_one_component_off(people, tmp_path):
    out = tmp_path / "a" / "out"
    out.parent.mkdir()
    cmd = [*fit_cmd(out, people, "--ablations", "--sensitivity-points", "0"), "--budget", "3"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr
    table = pd.read_csv(out / "ablations.csv")
    fitted = json.loads((out / "fitted.json").read_text())
    best = fitted["fit"]["chosen"]["trial"]
    assert list(table["ablation"]) == ["prior_sim", "prior_update", "sim_update"]  # all three, whatever they show
    assert (table["candidate"] == best).all()
    assert (table["separated"] == (table["ci_low"] > table["full_ci_high"])).all()
    assert (table["ci_low"] <= table["total_abcs"]).all() and (table["total_abcs"] <= table["ci_high"]).all()
    # The full model's score is the chosen candidate's own at the highest fidelity (4 runs).
    assert table["full_total_abcs"].iloc[0] == pytest.approx(fitted["fit"]["chosen"]["total_abcs"])
    assert fitted["fit"]["ablations"]["examined"] == [best]
    assert fitted["fit"]["ablations"]["unconstrained_best"]["trial"] == best
    switches = {"prior_sim": ("use_update", False), "prior_update": ("use_simulator", False),
                "sim_update": ("prior", "uniform")}  # fmt: skip
    folder = out / "ablations" / f"t{best:04d}"
    for name, (switch, value) in switches.items():
        runs = pd.read_csv(folder / f"{name}.csv")
        assert set(runs["Trial"]) == {"Bridge_A", "Nudge_A"} and runs["Idx"].max() == 3
        meta = json.loads((folder / f"{name}.csv.meta.json").read_text())
        assert meta["resolved"][switch] == value  # the component switched off
        assert meta["resolved"]["threshold"] == fitted["parameters"]["threshold"]  # at the optimum
        assert f"candidate {best}: ablation {name}: total ABCS" in r.stdout
    before = {p.name: p.read_bytes() for p in folder.glob("*.csv")}
    again = subprocess.run([*cmd, "--resume"], capture_output=True, text=True, timeout=900)
    assert again.returncode == 0, again.stderr
    assert {p.name: p.read_bytes() for p in folder.glob("*.csv")} == before  # nothing played again
    pd.testing.assert_frame_equal(pd.read_csv(out / "ablations.csv"), table)
    bad = subprocess.run([*fit_cmd(tmp_path / "b", people, "--ablations", "--agent", "prior_sim")],
                         capture_output=True, text=True)  # fmt: skip
    assert bad.returncode == 1 and "--ablations checks a fit of the full SSUP" in bad.stderr
    bad = subprocess.run([*fit_cmd(tmp_path / "c", people, "--ablations-among", "2")], capture_output=True, text=True)
    assert bad.returncode == 1 and "give --ablations too" in bad.stderr

    # The paper's result as a constraint: the best of the 3 best candidates whose ablations are
    # all separated, examined in order of total ABCS, each stopped at its first overlap.
    search = pd.read_csv(out / "search.csv")
    complete = search[search["state"] == "complete"].sort_values(["total_abcs", "trial"])
    among = subprocess.run([*cmd, "--resume", "--ablations-among", "3"], capture_output=True, text=True, timeout=900)
    assert among.returncode == 0, among.stderr
    table = pd.read_csv(out / "ablations.csv")
    record = json.loads((out / "fitted.json").read_text())["fit"]
    examined = record["ablations"]["examined"]
    assert examined == list(complete["trial"])[: len(examined)] and examined[0] == best
    assert list(dict.fromkeys(table["candidate"])) == examined
    for number in examined:
        rows = table[table["candidate"] == number]
        whole = len(rows) == 3 and rows["separated"].all()
        assert record["ablations"]["separated"][str(number)] == whole
        if not whole:  # stopped at its first overlapping ablation
            assert list(rows["separated"]) == [True] * (len(rows) - 1) + [False]
    chosen = record["ablations"]["chosen"]
    if chosen is None:  # none separated: the unconstrained best is kept, and the command says so
        assert len(examined) == min(3, len(complete)) and record["chosen"]["trial"] == best
        assert "none of the" in among.stderr
    else:
        assert chosen == examined[-1] and record["chosen"]["trial"] == chosen
        assert table[table["chosen"]]["candidate"].unique().tolist() == [chosen]
    assert record["ablations"]["unconstrained_best"]["trial"] == best


def test_the_ablation_constraint_chooses_the_best_candidate_whose_ablations_are_all_separated(
    people, tmp_path, monkeypatch
):
    """The choice rule alone, on stated checks: candidates in order of total ABCS, the first with
    all three ablations separated chosen, the ones above it recorded with where they failed."""
    from virtualtools.experiment import fit_ablations as fa
    from virtualtools.experiment.fit import Candidate, FitResult

    search = Search("ssup", load_levels(LEVELS), people, tmp_path / "out", params=["threshold"], base=BASE,
                    fidelities=[2, 4])  # fmt: skip
    search.out.mkdir(parents=True)

    def cand(n, value, state="complete"):
        return Candidate(n, {"threshold": 0.1 * (n + 1)}, state, {4: value} if state == "complete" else {2: value},
                         {4: (1.0, 0.1)})  # fmt: skip

    cands = [cand(0, 2.0), cand(1, 1.5), cand(2, 1.0, "pruned"), cand(3, 1.7), cand(4, 1.9)]
    result = FitResult(search.out, cands, cands[1], {})
    # Candidate 1 (the optimum): Prior + Simulator overlaps; candidate 3: all three apart.
    verdicts = {1: [(2.0, 1.9)], 3: [(2.5, 2.2), (3.0, 2.2), (3.1, 2.2)]}

    def fake(search_, candidate, *, stop_at_overlap, replicates, progress):
        assert stop_at_overlap
        return [
            fa.AblationCheck(
                candidate.number, name, 4, abcs, (abcs - 0.1, abcs + 0.1), full, (full - 0.5, full), 0.01, 0.02
            )  # fmt: skip
            for name, (abcs, full) in zip(fa.ABLATIONS, verdicts[candidate.number], strict=False)
        ]

    monkeypatch.setattr(fa, "check_candidate", fake)
    choice = fa.check_ablations(search, result, among=3)
    assert [c.number for c in choice.examined] == [1, 3] and choice.chosen.number == 3
    table = pd.read_csv(search.out / "ablations.csv")
    assert list(table["candidate"]) == [1, 3, 3, 3] and list(table["chosen"]) == [False, True, True, True]
    assert list(table["separated"]) == [False, True, True, True]
    chosen = fa.constrained_result(search, result, choice)
    assert chosen.best.number == 3 and chosen.config["threshold"] == pytest.approx(0.4)
    record = fa.ablation_record(result, choice, 3)
    assert record["chosen"] == 3 and record["separated"] == {"1": False, "3": True}
    assert record["unconstrained_best"] == {"trial": 1, "total_abcs": 1.5, "runs": 4}
    # Among 1: the optimum alone, and it is kept when its ablations overlap.
    monkeypatch.setattr(fa, "check_candidate", lambda *a, **k: fake(*a, **{**k, "stop_at_overlap": True}))
    alone = fa.check_ablations(search, result, among=1)
    assert [c.number for c in alone.examined] == [1] and alone.chosen is None
    assert fa.constrained_result(search, result, alone) is result
    with pytest.raises(FitError, match=">= 1 candidate"):
        fa.check_ablations(search, result, among=0)


def test_a_configuration_that_cannot_play_a_level_is_recorded_as_unplayable(tmp_path):
    """sigma_x = 2 px puts every prior draw of Bridge_B's largest tool beside an object, where it
    never fits: that candidate is unplayable, with the agent's reason, and the search says so."""
    from virtualtools.experiment.fit import candidates, run_search

    level = load_levels([SUITE_DIR / "Bridge_B.json"])
    run_sweep("ssup", load_levels(LEVELS[:1]), 1, tmp_path / "truth.csv", config=BASE, seed=1)
    people = people_from_runs(tmp_path / "truth.csv", tmp_path / "people.csv")
    people_b = pd.read_csv(people).assign(Trial="Bridge_B")
    people_b.to_csv(tmp_path / "people_b.csv", index=False)
    search = Search("ssup", level, tmp_path / "people_b.csv", tmp_path / "out", params=["threshold"],
                    fidelities=[1], base={**BASE, "sigma_x": 2.0})  # fmt: skip
    with pytest.raises(FitError, match=r"candidate 0 was unplayable: level 'Bridge_B': no legal placement of tool"):
        run_search(search, 1)
    optuna = pytest.importorskip("optuna")
    study = optuna.load_study(study_name="fit", storage=f"sqlite:///{tmp_path / 'out' / 'study.db'}")
    (only,) = candidates(study, [1])
    assert only.state == "unplayable" and only.runs == 0 and "12800" in only.why


HARD = [SUITE_DIR / f"{name}.json" for name in ("PropTable", "CupCart", "LowBridge_B", "Bridge_B")]
THINKER = {"n_init": 1, "n_sims": 1, "threshold": 1.0}  # never acts early: n_iters sets how long it thinks


@pytest.mark.slow
def test_parameter_recovery_the_fit_finds_how_long_the_model_that_made_the_data_thought(tmp_path):
    """Parameter recovery: people's files made of 16 runs per level of SSUP with n_iters = 1 and
    with n_iters = 8 (seed 1), each fitted over n_iters (1-10, 8 runs per level, seed 0). With T
    = 1 the model imagines n_iters proposals before every placement, so n_iters sets how good its
    placements are. The objective is flat above about 5 (like SSUP's in S5, Fig. S2: more
    thinking stops paying), so the check is that each fit lands on its own side: 1 or 2 for the
    quick thinker, 4 or more for the slow one."""
    (tmp_path / "base.json").write_text(json.dumps(THINKER))
    levels = [w for p in HARD for w in ("--levels", str(p))]
    recovered = {}
    for truth in (1, 8):
        d = tmp_path / f"truth{truth}"
        d.mkdir()
        run_sweep("ssup", load_levels(HARD), 16, d / "runs.csv", config={**THINKER, "n_iters": truth}, seed=1)
        people = people_from_runs(d / "runs.csv", d / "people.csv")
        cmd = [str(VTOOLS), "fit", *levels, "--humans", str(people), "--out", str(d / "fit"), "--params", "n_iters",
               "--budget", "6", "--fidelities", "8", "--config", str(tmp_path / "base.json"),
               "--sensitivity-points", "0"]  # fmt: skip
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
        assert r.returncode == 0, r.stderr
        recovered[truth] = json.loads((d / "fit" / "fitted.json").read_text())["parameters"]["n_iters"]
        search = pd.read_csv(d / "fit" / "search.csv")
        tried = search.loc[search["duplicate_of"].isna(), "n_iters"]
        assert tried.is_unique and len(tried) >= 3  # repeats were answered from the record, not played
    assert recovered[1] <= 2 and recovered[8] >= 4, recovered
