"""Verified scoring: the engine plays every counted placement again, and a log that claims what
the engine does not give is refused (or, with --trust-outcomes, scored and marked unverified)."""

from __future__ import annotations

import json

import pandas as pd
import pytest
from typer.testing import CliRunner

from virtualtools.benchmark import load_setups
from virtualtools.benchmark.scoring import COLUMNS, LogError, score_log
from virtualtools.benchmark.verify import VerificationError, counted
from virtualtools.cli import app
from virtualtools.world.simulate import check_many, simulate_many

PEOPLE = "generated_to_people"
CORNERS = [(x, y) for y in (585.0, 560.0, 530.0, 500.0, 470.0) for x in (15.0, 585.0, 300.0, 60.0, 540.0)]


def claims(setups, setup, where, *, folds=None) -> pd.DataFrame:
    """One placement per test level of each fold, each claimed a success; ``where(name)`` gives
    (tool, (x, y))."""
    rows = []
    for f in setups.setup(setup):
        if folds is not None and f.index not in folds:
            continue
        for lv in f.test:
            tool, (x, y) = where(lv)
            rows.append((setup, f.index, lv, 1, tool, x, y, "success", 0, 0))
    return pd.DataFrame(rows, columns=[*COLUMNS, "run"])


def write(df, tmp_path, name="claims.csv"):
    path = tmp_path / name
    df.to_csv(path, index=False)
    return path


def a_legal_failure(level):
    """A legal placement of ``level`` that does not solve it (an empty corner, most often)."""
    for tool in level.tool_order:
        acts = [(tool, p) for p in CORNERS]
        legal = [a for a, c in zip(acts, check_many(level, acts), strict=True) if c.legal]
        for a, o in zip(legal, simulate_many(level, legal), strict=True):
            if not o.success:
                return a
    raise AssertionError(f"no legal failing corner on {level.name}")


def an_overlap(level):
    """A placement inside a static object: illegal."""
    for tool in level.tool_order:
        for x in range(15, 600, 30):
            for y in range(15, 600, 30):
                c = check_many(level, [(tool, (float(x), float(y)))])[0]
                if not c.legal and c.reason.value != "outside":
                    return tool, (float(x), float(y))
    raise AssertionError(f"no overlapping placement on {level.name}")


def test_claimed_successes_out_of_the_world_are_refused_and_trusted_only_when_asked(shared_levels, tmp_path):
    s = load_setups()
    path = write(claims(s, PEOPLE, lambda lv: ("obj1", (9999.0, 9999.0))), tmp_path)
    with pytest.raises(VerificationError, match=r"does not give 200 of the 200 counted placement\(s\) \(200 run"):
        score_log(path, s, PEOPLE, levels=shared_levels)
    trusted = score_log(path, s, PEOPLE, trust_outcomes=True)  # the attack the issue names: 1.0 unverified
    assert trusted.summary()["auccess10"][0] == 1.0 and trusted.verified is False
    runner = CliRunner()
    out = runner.invoke(app, ["evaluate", "--runs", str(path), "--levels", str(shared_levels)])
    assert out.exit_code == 1
    assert "line 2: fold 0" in out.output and "claimed success, the engine gives illegal" in out.output
    assert "... and 195 more" in out.output and "--trust-outcomes" in out.output
    out = runner.invoke(app, ["evaluate", "--runs", str(path), "--trust-outcomes", "--json", str(tmp_path / "t.json")])
    assert out.exit_code == 0 and "UNVERIFIED" in out.output
    assert json.loads((tmp_path / "t.json").read_text())["verified"] is False


def test_claimed_successes_at_legal_failures_and_overlaps_are_refused(shared_levels, tmp_path):
    s = load_setups()
    levels = {lv: s.level(lv, shared_levels) for lv in s.fold(PEOPLE, 0).test}
    fail = {lv: a_legal_failure(level) for lv, level in levels.items()}
    path = write(claims(s, PEOPLE, fail.get, folds={0}), tmp_path, "corners.csv")
    with pytest.raises(VerificationError) as e:
        score_log(path, s, PEOPLE, levels=shared_levels, partial=True)
    assert "20 of the 20" in str(e.value) and "claimed success, the engine gives failure" in str(e.value)
    # The same placements claimed as failures are what the engine says: scored, verified.
    honest = write(claims(s, PEOPLE, fail.get, folds={0}).assign(outcome="failure"), tmp_path, "honest.csv")
    res = score_log(honest, s, PEOPLE, levels=shared_levels, partial=True)
    assert res.verified is True and res.summary()["auccess10"][0] == 0.0
    assert res.verification.placements == 20 and res.verification.simulated == 0  # the cache kept them
    overlap = {lv: an_overlap(level) for lv, level in list(levels.items())[:3]}
    df = claims(s, PEOPLE, lambda lv: overlap.get(lv, fail[lv]), folds={0}).assign(outcome="failure")
    with pytest.raises(VerificationError, match="claimed failure, the engine gives illegal"):
        score_log(write(df, tmp_path, "overlap.csv"), s, PEOPLE, levels=shared_levels, partial=True)


def test_an_illegal_claim_at_a_legal_place_is_refused_too(shared_levels, tmp_path):
    """Illegal placements are not attempts, so calling a real attempt illegal would hide a failure."""
    s = load_setups()
    name = s.fold(PEOPLE, 0).test[0]
    tool, (x, y) = a_legal_failure(s.level(name, shared_levels))
    rows = [(PEOPLE, 0, name, 0, tool, x, y, "illegal", 0, 0)]
    df = pd.DataFrame(rows, columns=[*COLUMNS, "run"])
    others = claims(s, PEOPLE, lambda lv: ("obj1", (9999.0, 9999.0)), folds={0}).assign(outcome="illegal", attempt=0)
    df = pd.concat([df, others[others["level"] != name]])
    with pytest.raises(VerificationError, match="claimed illegal, the engine gives failure"):
        score_log(write(df, tmp_path), s, PEOPLE, levels=shared_levels, partial=True)


def test_only_counted_rows_are_played_and_the_cache_can_be_bypassed(shared_levels, tmp_path):
    s = load_setups()
    name = s.fold(PEOPLE, 0).test[0]
    level = s.level(name, shared_levels)
    tool, (x, y) = a_legal_failure(level)
    fold0 = claims(s, PEOPLE, lambda lv: ("obj1", (9999.0, 9999.0)), folds={0}).assign(outcome="illegal", attempt=0)
    win = next(
        (t, (float(px), float(py)))
        for t in level.tool_order
        for px in range(10, 600, 20)
        for py in range(10, 600, 20)
        if simulate_many(level, [(t, (float(px), float(py)))])[0].success
    )
    rows = pd.DataFrame(
        [
            (PEOPLE, 0, name, 1, tool, x, y, "failure", 2, 0),
            (PEOPLE, 0, name, 2, win[0], *win[1], "success", 2, 0),
            (PEOPLE, 0, name, 3, "obj1", 9999.0, 9999.0, "success", 2, 0),  # after the success: not counted
        ],
        columns=[*COLUMNS, "run"],
    )
    df = pd.concat([rows, fold0[fold0["level"] != name]], ignore_index=True)
    assert len(counted(df.assign(outcome=df["outcome"].map({"success": 1, "failure": 0, "illegal": -1})))) == 21
    path = write(df, tmp_path)
    res = score_log(path, s, PEOPLE, levels=shared_levels, partial=True)
    assert res.verified and res.verification.placements == 21
    fresh = score_log(path, s, PEOPLE, levels=shared_levels, partial=True, cache=False)
    assert fresh.verification.simulated == 21  # every counted one played again, none read from the cache
    assert fresh.per_fold.equals(res.per_fold)


def test_a_tool_the_level_does_not_have_is_named(shared_levels, tmp_path):
    s = load_setups()
    path = write(claims(s, PEOPLE, lambda lv: ("hammer", (300.0, 300.0)), folds={0}), tmp_path)
    with pytest.raises(LogError, match=r"line 2: tool 'hammer' is not a tool of level"):
        score_log(path, s, PEOPLE, levels=shared_levels, partial=True)


def test_a_generated_to_people_log_needs_the_levels_to_be_verified(tmp_path):
    s = load_setups()
    path = write(claims(s, PEOPLE, lambda lv: ("obj1", (9999.0, 9999.0)), folds={0}), tmp_path)
    out = CliRunner().invoke(app, ["evaluate", "--runs", str(path), "--partial"])
    assert out.exit_code == 1 and "give the folder that holds" in out.output
