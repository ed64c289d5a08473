"""Two baselines every agent should beat, both deterministic.

**Exact random** (:func:`random_baseline`): guessing *with replacement*, as
:mod:`virtualtools.agents.guessing` defines it: each attempt picks a tool uniformly and a
uniform legal position, independently of earlier attempts, so it succeeds with p(level) = the
mean over tools of the tool's exact grid rate (:func:`agents.guessing.tool_rates`, grid step
``STEP`` = 20 px at cell centres, as the bundled levels' ``meta.guessing_grid``). Then
P(solved within k) = 1 - (1 - p)^k and every metric is its exact expectation (no sampling).
Rates are cached per level content hash and engine under ``cache_dir()/guessing``.

**Cache ranking** (:func:`ranking_log`), PHYRE's memorisation baseline: a fixed, seeded set of
candidate actions (``per_tool`` points per tool slot, uniform over the world) is simulated on
every level; on a fold's training levels each candidate is scored by its mean paper reward
(1 on success, else 1 - d/d0) over the levels where it is legal; on each test level the
candidates are tried best first (illegal ones skipped: not attempts) until one succeeds.
Tools are matched by slot (``tool_order`` index), the only correspondence across levels.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from .scoring import COLUMNS, Result, from_level_metrics, geometric_metrics
from .setups import Setups

STEP = 20  # px: the levels package's grid (levels/grid_rate.py), offset STEP/2
PER_TOOL = 50
MAX_ATTEMPTS = 100


def _key(level: Any, what: str) -> Path:
    from ..envs.cache import cache_dir
    from ..world.versions import engine_version

    name = re.sub(r"[^A-Za-z0-9_.-]", "_", level.name or "level")
    eng = hashlib.sha256(engine_version().encode()).hexdigest()[:12]
    return cache_dir() / what / f"{name}-{level.content_hash()[:16]}-{eng}"


def _store(path: Path, text: str) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(text)
        os.replace(tmp, path)  # readers never see half a file
    except OSError:
        pass  # an unwritable cache only costs time


def guessing_rate(level: Any, *, step: int = STEP, executor: Any = None) -> dict[str, float]:
    """Per tool, the exact guessing rate of ``level`` on the grid (cached)."""
    from ..agents.guessing import tool_rates

    path = _key(level, "guessing").with_name(_key(level, "guessing").name + f"-s{step}.json")
    try:
        return {k: float(v) for k, v in json.loads(path.read_text()).items()}
    except (OSError, ValueError):
        pass
    rates = {t: r.rate for t, r in tool_rates(level, step=step, executor=executor).items()}
    _store(path, json.dumps(rates))
    return rates


def random_baseline(
    setups: Setups,
    setup: str,
    *,
    people_levels: str | Path | None = None,
    people: str | Path | None = None,
    executor: Any = None,
    progress: Callable[[str, float], None] | None = None,
    folds: Sequence[int] | None = None,
) -> Result:
    """The exact random baseline on every fold of ``setup`` (or the ``folds`` given); with
    ``people`` (a FullGameSuccessData.csv) also its human-fit metrics (guessing scored like a
    10-attempt run)."""
    chosen = chosen_folds(setups, setup, folds)
    p: dict[str, float] = {}
    for name in dict.fromkeys(lv for f in chosen for lv in f.test):
        rates = guessing_rate(setups.level(name, people_levels), executor=executor)
        p[name] = float(np.mean(list(rates.values())))
        if progress:
            progress(name, p[name])
    rows = [{"fold": f.index, "level": lv, **geometric_metrics(p[lv])} for f in chosen for lv in f.test]
    result = from_level_metrics(setup, "exact random (guessing with replacement)", pd.DataFrame(rows))
    if people is not None:
        _guessing_fit(result, setups, chosen, p, people)
    return result


def chosen_folds(setups: Setups, setup: str, folds: Sequence[int] | None) -> tuple:
    """The folds of ``setup`` to play: all, or those numbered in ``folds``."""
    every = setups.setup(setup)
    return every if folds is None else tuple(setups.fold(setup, int(i)) for i in folds)


def _guessing_fit(result: Result, setups: Setups, chosen: tuple, p: dict[str, float], people: str | Path) -> None:
    from ..analysis.loading import Dataset, read_people
    from ..analysis.metrics import compare
    from ..analysis.outcomes import Conventions, GuessingOutcomes
    from .scoring import HUMAN_METRICS

    humans = read_people(people)
    fit = []
    for f in chosen:
        lv = sorted(x for x in f.test if x in setups.people and x in humans.outcomes)
        if lv:
            ds = Dataset("guessing", "exact", {x: GuessingOutcomes(p[x], capped=True) for x in lv})
            # guessing_capped: scored like every other row's 10-attempt runs (analysis rules G2, G3)
            m = compare(humans, [ds], conventions=Conventions(guessing_capped=True), replicates=0, levels=lv).models[0]
            fit.append({"fold": f.index, **{k: getattr(m, k) for k in HUMAN_METRICS}})
    if fit:
        result.per_fold = result.per_fold.join(pd.DataFrame(fit).set_index("fold"))


# ----- cache ranking --------------------------------------------------------------------------
def candidates(per_tool: int = PER_TOOL, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """The candidate actions: tool slots (3·per_tool,) and positions (3·per_tool, 2)."""
    slots, pts = [], []
    for ti in range(3):
        rng = np.random.default_rng([seed, ti, 0xCA])
        pts.append(np.round(rng.uniform(0, 600, (per_tool, 2)), 1))
        slots.append(np.full(per_tool, ti))
    return np.concatenate(slots), np.concatenate(pts)


def outcomes(
    level: Any, per_tool: int = PER_TOOL, seed: int = 0, executor: Any = None, *, cache: bool = True
) -> dict[str, np.ndarray]:
    """Every candidate on ``level``: ``legal``, ``success``, ``reward`` (NaN where illegal);
    cached unless ``cache`` is False (then computed afresh and not stored)."""
    from ..world.reward import baseline_distance
    from ..world.simulate import check_many, simulate_many

    path = _key(level, "ranking").with_name(_key(level, "ranking").name + f"-n{per_tool}-s{seed}.npz")
    try:
        if cache:
            with np.load(path) as z:
                return {k: z[k] for k in ("legal", "success", "reward")}
    except (OSError, ValueError, KeyError):
        pass
    slots, pts = candidates(per_tool, seed)
    acts = [(level.tool_order[int(t)], (float(x), float(y))) for t, (x, y) in zip(slots, pts, strict=True)]
    legal = np.array([c.legal for c in check_many(level, acts)], bool)
    outs = simulate_many(level, [a for a, ok in zip(acts, legal, strict=True) if ok], executor=executor)
    success = np.zeros(len(acts), bool)
    reward = np.full(len(acts), np.nan)
    d0 = baseline_distance(level)
    idx = np.flatnonzero(legal)
    success[idx] = [o.success for o in outs]
    dist = np.array([o.min_distance for o in outs], float)
    usable = math.isfinite(d0) and d0 > 0
    reward[idx] = np.where(success[idx], 1.0, (1.0 - dist / d0) if usable else 0.0)
    data = {"legal": legal, "success": success, "reward": reward}
    if not cache:
        return data
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f"{path.stem}.{os.getpid()}.tmp.npz")
        np.savez(tmp, **data)
        os.replace(tmp, path)
    except OSError:
        pass
    return data


def ranking(train_rewards: np.ndarray) -> np.ndarray:
    """Candidate indices, best first, by mean reward over the training levels where each is
    legal (NaN entries); a candidate legal on none comes last. Ties keep candidate order."""
    legal = np.isfinite(train_rewards)
    n = legal.sum(axis=0)
    mean = np.where(n > 0, np.where(legal, train_rewards, 0.0).sum(axis=0) / np.maximum(n, 1), -np.inf)
    return np.argsort(-mean, kind="stable")


def ranking_log(
    setups: Setups,
    setup: str,
    *,
    per_tool: int = PER_TOOL,
    seed: int = 0,
    max_attempts: int = MAX_ATTEMPTS,
    people_levels: str | Path | None = None,
    executor: Any = None,
    progress: Callable[[str], None] | None = None,
    folds: Sequence[int] | None = None,
    cache: bool = True,
) -> pd.DataFrame:
    """The cache-ranking baseline's attempt log on every fold of ``setup`` (or the ``folds``
    given), in ``COLUMNS``; ``cache``: read and keep the candidates' outcomes in the cache."""
    chosen = chosen_folds(setups, setup, folds)
    names: dict[str, None] = {}
    for f in chosen:
        names.update(dict.fromkeys(f.train + f.test))
    table = {}
    for name in names:
        level = setups.level(name, people_levels)
        table[name] = (level.tool_order, outcomes(level, per_tool, seed, executor, cache=cache))
        if progress:
            progress(name)
    slots, pts = candidates(per_tool, seed)
    rows = []
    for f in chosen:
        order = ranking(np.array([table[n][1]["reward"] for n in f.train]))
        for name in f.test:
            tools, o = table[name]
            attempt = 0
            for k in order:
                legal = bool(o["legal"][k])
                attempt += legal
                outcome = "illegal" if not legal else "success" if o["success"][k] else "failure"
                rows.append((setup, f.index, name, attempt if legal else 0, tools[int(slots[k])],
                             float(pts[k, 0]), float(pts[k, 1]), outcome, 0))  # fmt: skip
                if outcome == "success" or attempt >= max_attempts:
                    break
    return pd.DataFrame(rows, columns=list(COLUMNS))


def people_result(setups: Setups, setup: str, people: str | Path, *, folds: Sequence[int] | None = None) -> Result:
    """People's own row on the test levels with people's data: their solve counts (counted
    placements, PAPER-METRICS H3-H5) scored as an agent's, fold by fold (they are the same in
    every fold). People had 120 s and no attempt limit, so their curve goes on after 10."""
    from ..analysis.loading import read_people
    from .scoring import level_metrics

    humans = read_people(people)
    rows = []
    for f in chosen_folds(setups, setup, folds):
        for lv in f.test:
            if lv in setups.people and lv in humans.outcomes:
                rows.append({"fold": f.index, "level": lv, **level_metrics(humans.outcomes[lv].solve_at)})
    if not rows:
        from .setups import SetupError

        raise SetupError(f"no test level of {setup!r} has people's data in {people}")
    result = from_level_metrics(setup, f"people ({Path(people).name})", pd.DataFrame(rows), humans.notes)
    result.verified = None  # their recorded outcomes: nothing an engine could check
    return result
