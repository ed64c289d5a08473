"""Scoring attempt logs on a frozen setup: AUCCESS@10 (the headline), AUCCESS@100, solved
within 10, mean attempts and simulations per attempt, per level, per fold, then mean ± sd over
the folds; on levels with people's data also the human-fit metrics of :mod:`virtualtools.analysis`.

A log (CSV) has one row per placement: ``setup, fold, level, attempt, tool, x, y, outcome,
simulations`` and optionally ``run`` (several runs of one level in one fold are averaged).
``outcome`` is ``success``, ``failure`` or ``illegal`` (also ``1``/``0``/``true``/``false``).
Illegal placements are not attempts: their rows are allowed and ignored, except that their
simulations still count as compute. ``attempt`` numbers the legal placements of a run 1, 2, ...
A run's rows after its first success are ignored (with a note).

Metrics of one run: solved at attempt ``a`` (``inf`` if not); s_k = P(a <= k) over the runs of
a level; AUCCESS@K = sum_k w_k s_k / sum_k w_k over k = 1..K with w_k = log(k+1) - log(k)
(PHYRE); solved within 10 = s_10; attempts = min(a, 10) (an unsolved run counts 10, as model runs
do in the paper). A log with fewer than K attempts scores the missing ones as failures.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..analysis.metrics import auccess
from ..portable import powi, seq_sum
from .errors import LogError
from .setups import Setups

COLUMNS = ("setup", "fold", "level", "attempt", "tool", "x", "y", "outcome", "simulations")
OUTCOMES = {"success": 1, "1": 1, "true": 1, "failure": 0, "fail": 0, "0": 0, "false": 0, "illegal": -1}
HEADLINE = "auccess10"
METRICS = ("auccess10", "auccess100", "solved10", "attempts", "sims_per_attempt")
LABELS = {
    "auccess10": "AUCCESS@10",
    "auccess100": "AUCCESS@100",
    "solved10": "solved within 10",
    "attempts": "mean attempts (of 10)",
    "sims_per_attempt": "simulations per attempt",
    "total_abcs": "total ABCS vs people",
    "attempt_rmse": "attempts RMSE vs people",
    "accuracy_rmse": "accuracy RMSE vs people",
    "r_attempts": "r(attempts) with people",
    "r_accuracy": "r(accuracy) with people",
}
HUMAN_METRICS = ("total_abcs", "attempt_rmse", "accuracy_rmse", "r_attempts", "r_accuracy")


def level_metrics(solved_at: np.ndarray, sims: float = math.nan, attempts_played: int = 0) -> dict[str, float]:
    """The metrics of one level from its runs' solve attempts (``inf`` = unsolved)."""
    a = np.asarray(solved_at, float)
    s = lambda k_max: (a[:, None] <= np.arange(1, k_max + 1)[None, :]).mean(axis=0)  # noqa: E731
    return {
        "auccess10": auccess(s(10)),
        "auccess100": auccess(s(100)),
        "solved10": float((a <= 10).mean()),
        "attempts": float(np.minimum(a, 10).mean()),
        "sims_per_attempt": sims / attempts_played if attempts_played else math.nan,
    }


def geometric_metrics(p: float) -> dict[str, float]:
    """The exact expected metrics of an agent whose every attempt succeeds independently with
    probability ``p`` (guessing with replacement): P(solved within k) = 1 - (1 - p)^k."""
    k = np.arange(1, 101)
    s = 1.0 - powi(1.0 - p, k)
    return {
        "auccess10": auccess(s[:10]),
        "auccess100": auccess(s),
        "solved10": float(s[9]),
        "attempts": seq_sum(powi(1.0 - p, np.arange(10))),  # E[min(G, 10)]
        "sims_per_attempt": 0.0,
    }


@dataclass
class Result:
    """A scored log: per (fold, level) metrics and per fold means; ``human`` per fold (or empty)."""

    setup: str
    source: str
    per_level: pd.DataFrame  # columns fold, level, *METRICS
    per_fold: pd.DataFrame  # index fold, columns METRICS (+ HUMAN_METRICS)
    notes: list[str] = field(default_factory=list)
    # True: every counted outcome was given by the engine (verified, or computed by it);
    # False: scored as the log claims (trust_outcomes); None: not an agent's log (people's row).
    verified: bool | None = True
    verification: Any = None  # the verify.Verification of a verified log

    def summary(self) -> dict[str, tuple[float, float]]:
        """Metric -> (mean, sd over folds; sd with ddof 1, NaN for one fold)."""
        out = {}
        for c in self.per_fold.columns:
            v = self.per_fold[c].to_numpy(float)
            n = int(np.isfinite(v).sum())
            mean = float(np.nanmean(v)) if n else math.nan
            out[c] = (mean, float(np.nanstd(v, ddof=1)) if n > 1 else math.nan)
        return out

    def table(self) -> str:
        """The summary as aligned text lines (mean ± sd over folds; the mean alone for one fold)."""
        status = {True: "", False: ", UNVERIFIED (outcomes as the log claims them)", None: ""}[self.verified]
        lines = [f"{self.setup}: {len(self.per_fold)} fold(s), {self.source}{status}"]
        for c, (m, sd) in self.summary().items():
            spread = f" ± {sd:.4f}" if math.isfinite(sd) else ""
            lines.append(f"  {LABELS.get(c, c):<26} {m:8.4f}{spread}")
        return "\n".join(lines)


def from_level_metrics(setup: str, source: str, per_level: pd.DataFrame, notes: list[str] | None = None) -> Result:
    """Fold means (each test level weighted equally) of per (fold, level) metrics."""
    per_fold = per_level.groupby("fold")[list(METRICS)].mean()
    return Result(setup, source, per_level, per_fold, list(notes or []))


def read_log(path: str | Path, setups: Setups, setup: str, *, partial: bool = False) -> tuple[pd.DataFrame, list[str]]:
    """The legal attempts of a log, checked against ``setup``: columns fold, level, run,
    attempt, success, simulations; and notes. Raises :class:`LogError` naming what is wrong."""
    path = Path(path)
    notes: list[str] = []
    try:
        df = pd.read_csv(path, dtype=str, keep_default_na=False)
    except FileNotFoundError:
        raise LogError(f"{path}: no such file") from None
    except (OSError, ValueError, pd.errors.ParserError) as e:
        raise LogError(f"{path}: not a readable CSV file ({e})") from None
    df.columns = [c.strip() for c in df.columns]
    missing = [c for c in COLUMNS if c not in df.columns]
    if missing:
        raise LogError(f"{path}: missing column(s) {missing}; expected {list(COLUMNS)} (+ optional run), "
                       f"found {list(df.columns)}")  # fmt: skip
    if df.empty:
        raise LogError(f"{path}: no rows")
    row = lambda i: f"{path}: line {int(i) + 2}"  # noqa: E731  (the header is line 1)
    bad = df.index[df["setup"].str.strip() != setup]
    if len(bad):
        raise LogError(f"{row(bad[0])}: setup {df['setup'][bad[0]]!r}, but this is scored as {setup!r}")
    outcome = df["outcome"].str.strip().str.lower().map(OUTCOMES)
    if outcome.isna().any():
        i = df.index[outcome.isna()][0]
        raise LogError(f"{row(i)}: outcome {df['outcome'][i]!r}, expected success, failure or illegal")
    df.loc[outcome < 0, "attempt"] = "0"  # an illegal placement is no attempt: its number is ignored
    out = pd.DataFrame({"level": df["level"].str.strip(), "tool": df["tool"]})
    for col, what in (("fold", "int"), ("attempt", "int"), ("x", "num"), ("y", "num"), ("simulations", "count")):
        num = pd.to_numeric(df[col].str.strip(), errors="coerce")
        wrong = num.isna()
        if what != "num":
            wrong |= num < 0
        if what == "int":
            wrong |= num != num.round()
        if wrong.any():
            i = df.index[wrong][0]
            expected = {"int": "a non-negative integer", "num": "a number", "count": "a number >= 0"}[what]
            raise LogError(f"{row(i)}: column {col!r} is {df[col][i]!r}, expected {expected}")
        out[col] = num.astype(int) if what == "int" else num.astype(float)
    out["run"] = pd.to_numeric(df["run"], errors="coerce") if "run" in df.columns else 0
    if out["run"].isna().any():
        i = df.index[out["run"].isna()][0]
        raise LogError(f"{row(i)}: column 'run' is {df['run'][i]!r}, expected an integer")
    out["outcome"] = outcome.astype(int)
    folds = setups.setup(setup)
    for i in out.index[(out["fold"] < 0) | (out["fold"] >= len(folds))][:1]:
        raise LogError(f"{row(i)}: fold {out['fold'][i]}, but {setup!r} has folds 0..{len(folds) - 1}")
    for f, g in out.groupby("fold"):
        unknown = sorted(set(g["level"]) - set(folds[f].test))
        if unknown:
            raise LogError(f"{path}: fold {f}: level(s) {unknown[:5]} are not test levels of {setup!r} fold {f}")
    _check_attempts(out, path, row, notes)
    present = set(out["fold"])
    absent = [f.index for f in folds if f.index not in present]
    if absent and not partial:
        raise LogError(f"{path}: no rows for fold(s) {absent} of {setup!r} (every fold is scored)")
    for f in folds:
        if f.index in present:
            lacking = sorted(set(f.test) - set(out.loc[out["fold"] == f.index, "level"]))
            if lacking:
                raise LogError(
                    f"{path}: fold {f.index} has no rows for test level(s) {lacking[:5]}"
                    + (f" and {len(lacking) - 5} more" if len(lacking) > 5 else "")
                )
    if absent:
        notes.append(f"note: {path}: fold(s) {absent} absent, scored on the folds present (partial)")
    return out, notes


def _check_attempts(out: pd.DataFrame, path: Path, row, notes: list[str]) -> None:
    legal = out[out["outcome"] >= 0]
    for key, g in legal.groupby(["fold", "level", "run"]):
        nums = sorted(g["attempt"])
        if nums != list(range(1, len(nums) + 1)):
            dup = [a for a in nums if nums.count(a) > 1]
            i = g.index[0]
            detail = f"attempt {dup[0]} appears twice" if dup else f"attempts are {nums[:12]}"
            raise LogError(f"{row(i)}: fold {key[0]}, level {key[1]!r}, run {key[2]}: {detail}; "
                           "the legal attempts of a run are numbered 1, 2, 3, ...")  # fmt: skip
    first = legal[legal["outcome"] == 1].groupby(["fold", "level", "run"])["attempt"].min()
    after = legal.set_index(["fold", "level", "run"]).index.map(first).to_numpy(float) < legal["attempt"].to_numpy()
    if after.any():
        notes.append(f"note: {path}: {int(after.sum())} attempt(s) after a run's first success ignored")


def score_log(
    path: str | Path,
    setups: Setups,
    setup: str,
    *,
    people: str | Path | None = None,
    partial: bool = False,
    levels: str | Path | None = None,
    trust_outcomes: bool = False,
    executor: Any = None,
    cache: bool = True,
    progress: Callable[[str], None] | None = None,
) -> Result:
    """Score the log at ``path`` on ``setup``; with ``people`` (a FullGameSuccessData.csv) also
    the human-fit metrics on the test levels that have people's data.

    The counted placements are first played again with the engine (:mod:`.verify`; ``levels``
    is the folder of the levels with people's data, ``executor`` runs the simulations,
    ``cache`` keeps their outcomes) and a log claiming an outcome the engine does not give is
    refused with :class:`~.verify.VerificationError`. ``trust_outcomes`` scores the claims
    as they are and marks the result unverified."""
    df, notes = read_log(path, setups, setup, partial=partial)
    report = None
    if trust_outcomes:
        notes.append(f"note: {path}: scored as the log claims, not verified with the engine (--trust-outcomes)")
    else:
        from .verify import refusal, verify

        report = verify(df, setups, people_levels=levels, executor=executor, cache=cache, path=path,
                        progress=progress)  # fmt: skip
        if report.mismatches:
            raise refusal(path, report)
    rows = []
    for (f, lvl), g in df.groupby(["fold", "level"]):
        legal = g[g["outcome"] >= 0]
        solved = legal[legal["outcome"] == 1].groupby("run")["attempt"].min()
        runs = sorted(set(g["run"]))
        at = np.array([solved.get(r, math.inf) for r in runs], float)
        counted = legal[legal["attempt"] <= legal["run"].map(solved).fillna(math.inf)]
        sims = counted["simulations"].sum() + g.loc[g["outcome"] < 0, "simulations"].sum()
        m = level_metrics(at, float(sims), len(counted))
        rows.append({"fold": f, "level": lvl, **m, "solved_at": at})
    per_level = pd.DataFrame(rows)
    result = from_level_metrics(setup, str(path), per_level.drop(columns="solved_at"), notes)
    result.verified, result.verification = not trust_outcomes, report
    if people is not None:
        _human_fit(result, per_level, setups, setup, people)
    return result


def _human_fit(result: Result, per_level: pd.DataFrame, setups: Setups, setup: str, people: str | Path) -> None:
    from ..analysis.loading import Dataset, read_people
    from ..analysis.metrics import compare
    from ..analysis.outcomes import SampleOutcomes

    humans = read_people(people)
    result.notes += humans.notes
    fit = []
    for f, g in per_level.groupby("fold"):
        g = g[g["level"].isin(setups.people) & g["level"].isin(humans.outcomes)]
        if g.empty:
            continue
        outcomes = {
            r.level: SampleOutcomes.from_runs(np.where(np.isfinite(r.solved_at), r.solved_at, 11))
            for r in g.itertuples()
        }
        score = compare(humans, [Dataset("agent", result.source, outcomes)], replicates=0, levels=sorted(outcomes))
        m = score.models[0]
        fit.append({"fold": f, **{k: getattr(m, k) for k in HUMAN_METRICS}})
    if fit:
        result.per_fold = result.per_fold.join(pd.DataFrame(fit).set_index("fold"))
    else:
        result.notes.append(f"note: no test level of {setup!r} has people's data in {people}")
