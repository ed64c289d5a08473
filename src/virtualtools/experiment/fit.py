"""Fitting an agent's parameters to people (``vtools fit``): one joint, multi-fidelity,
resumable search with common random numbers.

**Objective.** A candidate configuration plays ``r`` runs per level (``runner.run_sweep``, seed
``seed``), and is scored against people with :func:`analysis.compare`: total ABCS (S5), lower is
better; the attempt and accuracy RMSEs are recorded beside it. Every candidate plays the same
run seeds (run ``i`` of level ``L`` is seeded by ``(seed, L, i)``): common random numbers, so two
candidates differ by their parameters, not by their luck.

**Search.** Optuna's TPE sampler (multivariate), over the parameters named, within
:data:`BOUNDS` (integers stay integers; the widths and the learning rate on a log scale). Optuna
was chosen over PyBADS because its studies live in a database that a killed search reopens, it
samples integers natively (three of SSUP's ten parameters are), and its sampler takes the
pruned, low-fidelity trials into account; PyBADS, the cognitive-modelling standard, handles noise
well but keeps its state in memory and treats every parameter as continuous. Each trial's
sampler is seeded from (seed, trial number), so the suggestions depend only on the search's
history: a search stopped and resumed suggests what an uninterrupted one would.

**Start.** The first candidate is the base configuration (``--config``; SSUP's fitted values
where it is silent, moved into the range where they lie outside it), so a search begins where
the last fit ended and can only improve on it; ``plan.json`` records it. ``start="defaults"``
takes the fitted parameters' unfitted defaults (``SSUPConfig()``'s starting guesses) instead:
a cross-validation starts there, since the fitted values were fitted on the held-out levels too.
A path starts from that configuration file's values (a flat table, or another search's
``fitted.json``), SSUP's fitted ones for parameters it lacks.

**Fidelities.** A candidate first plays ``fidelities[0]`` runs per level; it goes on to the next
fidelity (its run file extended: the first runs are reused, never played again) only if its
score is among the best ``1/eta`` of the scores at that fidelity so far (successive halving,
asynchronous: the first candidate always goes on). The chosen configuration is the best of those
that reached the highest fidelity.

**State.** Everything is in ``out/``: ``plan.json`` (what the search is; a resume must match it),
``study.db`` (the Optuna study), ``trials/tNNNN.csv`` (each candidate's runs), and, at the end,
``search.csv`` (one row per candidate), ``fitted.json`` (the chosen configuration, in the format
of ``agents/ssup_fitted.json``), ``noise.json`` (the objective's bootstrap sd at each fidelity,
for the chosen configuration) and the plots. A search killed at any point and started again
with ``resume`` finishes the candidate it was playing (its runs resumed) and goes on; no run is
played twice, and the result is the uninterrupted search's.
"""

from __future__ import annotations

import hashlib
import json
import logging
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..agents.base import AgentError
from ..errors import VirtualToolsError
from ..world import Level
from .runner import MAX_ATTEMPTS, load_config, make_agent, resolved, run_sweep

FIDELITIES = (8, 32, 125)
ETA = 3
STARTUP = 8  # trials drawn at random before TPE models the history
STARTS = ("fitted", "defaults")  # where the first candidate's fitted parameters come from (or a file)


@dataclass(frozen=True)
class Bound:
    """A parameter's search range: ``low`` to ``high``, integer or real, on a log scale or not;
    or, for a structural switch, its ``choices``."""

    low: float = math.nan
    high: float = math.nan
    integer: bool = False
    log: bool = False
    choices: tuple[Any, ...] | None = None

    def record(self) -> dict[str, Any]:
        """The bound as the plan records it (a range's record has no ``choices`` key)."""
        if self.choices is not None:
            return {"choices": list(self.choices)}
        return {"low": self.low, "high": self.high, "integer": self.integer, "log": self.log}

    def grid(self, points: int, centre: Any) -> list[Any]:
        """``points`` values spread over the range (geometrically on a log scale; integers
        rounded, repeats dropped), with ``centre`` among them; every choice of a switch."""
        if self.choices is not None:
            return list(self.choices)
        if self.log:
            xs = np.geomspace(self.low, self.high, points)
        else:
            xs = np.linspace(self.low, self.high, points)
        values = [int(round(x)) for x in xs] if self.integer else [float(x) for x in xs]
        return sorted(set(values) | {centre})


# SSUP's ten parameters (SSUPConfig): ranges wide enough for people, narrow enough to search.
BOUNDS: dict[str, Bound] = {
    "n_init": Bound(1, 10, integer=True),
    "n_sims": Bound(1, 8, integer=True),
    "n_iters": Bound(1, 10, integer=True),
    "threshold": Bound(0.3, 1.0),
    "epsilon": Bound(0.0, 1.0),
    "learning_rate": Bound(0.05, 2.0, log=True),
    "sigma_x": Bound(2.0, 100.0, log=True),
    # "Relatively uniform in y" (S2.1): below ~150 px the prior puts almost no mass on the legal
    # places of some tools (the joint refit's first candidates with sigma_y 23-128 could not play
    # Shafts_A/B or Falling_B: no legal draw in 12,800), so the range starts at the hand fit's 200.
    "sigma_y": Bound(200.0, 1000.0, log=True),
    "noise_direction": Bound(0.0, 0.6),
    "noise_elasticity": Bound(0.0, 0.6),
}
# Structural choices the published runs leave open (agents/ssup.py, note 11), fitted only when
# named: --params ...,retry_counterfactuals.
SWITCHES: dict[str, Bound] = {"retry_counterfactuals": Bound(choices=(False, True))}
BOUNDS_ALL = {**BOUNDS, **SWITCHES}
AGENTS = ("ssup", "prior_sim", "prior_update", "sim_update")


class FitError(VirtualToolsError, ValueError):
    """A fit that cannot start or resume: an unknown parameter, a bad fidelity, a changed plan."""


@dataclass(frozen=True)
class Candidate:
    """One candidate's record: its parameters, the fidelities it reached and its scores there."""

    number: int
    params: dict[str, Any]
    state: str  # "complete" (reached the highest fidelity), "pruned" or "unplayable"
    scores: dict[int, float]  # runs per level -> total ABCS
    rmse: dict[int, tuple[float, float]]  # runs per level -> (attempt RMSE, accuracy RMSE)
    why: str = ""  # for an "unplayable" candidate: the level it could not play, and why
    duplicate_of: int | None = None  # a repeated proposal: the candidate whose record it copies

    @property
    def runs(self) -> int:
        return max(self.scores, default=0)

    @property
    def value(self) -> float:
        return self.scores[self.runs] if self.scores else math.nan


@dataclass
class FitResult:
    """What a search found: every candidate, the chosen one, and where the files are."""

    out: Path
    candidates: list[Candidate]
    best: Candidate
    config: dict[str, Any]


def parse_params(names: str | Sequence[str] | None) -> list[str]:
    """The parameters to fit (all of :data:`BOUNDS` by default), checked."""
    if names is None:
        return list(BOUNDS)
    items = [n.strip() for n in (names.split(",") if isinstance(names, str) else names) if n.strip()]
    unknown = sorted(set(items) - set(BOUNDS_ALL))
    if unknown or not items:
        raise FitError(f"unknown parameter(s) {unknown} to fit; the parameters are {', '.join(BOUNDS_ALL)}")
    return list(dict.fromkeys(items))


def check_fidelities(fidelities: Sequence[int]) -> tuple[int, ...]:
    """Runs per level at each fidelity: positive and increasing."""
    fid = tuple(int(f) for f in fidelities)
    if not fid or any(f < 1 for f in fid) or any(b <= a for a, b in zip(fid, fid[1:], strict=False)):
        raise FitError(f"fidelities are increasing runs per level (e.g. 8,32,125), got {list(fidelities)}")
    return fid


def _within(bound: Bound, value: Any) -> Any:
    if bound.choices is not None:
        return value if value in bound.choices else bound.choices[0]
    v = min(max(value, bound.low), bound.high)
    return int(round(v)) if bound.integer else float(v)


def _sha(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


class Search:
    """A search's files and its objective (see the module docstring)."""

    def __init__(
        self,
        agent: str,
        levels: Sequence[tuple[str, Level]],
        humans: str | Path,
        out: str | Path,
        *,
        params: Sequence[str],
        fidelities: Sequence[int] = FIDELITIES,
        eta: int = ETA,
        seed: int = 0,
        base: dict[str, Any] | None = None,
        attempts: int = MAX_ATTEMPTS,
        executor: Any = None,
        start: str | Path = "fitted",
    ):
        from ..agents.ssup import SSUPConfig
        from ..analysis.loading import read_people

        if agent not in AGENTS:
            raise FitError(f"vtools fit fits {', '.join(AGENTS)}, not {agent!r}")
        if isinstance(eta, bool) or not isinstance(eta, int) or eta < 2:
            raise FitError(f"eta (the successive-halving factor) is an integer >= 2, got {eta!r}")
        self.agent, self.levels, self.out = agent, list(levels), Path(out)
        self.params, self.fidelities, self.eta, self.seed = list(params), check_fidelities(fidelities), eta, int(seed)
        self.base, self.attempts, self.executor = dict(base or {}), attempts, executor
        clash = sorted(set(self.base) & set(self.params))
        if clash:
            raise FitError(f"parameter(s) {clash} are both fitted and fixed by the base configuration")
        first = resolved(make_agent(agent, self.base))  # a bad base configuration fails now, with its message
        if start == "defaults":
            first |= {p: v for p, v in SSUPConfig().to_dict().items() if p in self.params}
        elif start != "fitted":
            if not Path(start).is_file():
                raise FitError(f"the start is one of {', '.join(STARTS)} or a configuration file, got {str(start)!r}")
            given = load_config(start)
            given = given.get("parameters", given)  # a search's fitted.json, or a flat table
            first |= resolved(make_agent(agent, {**{p: given[p] for p in self.params if p in given}, **self.base}))
            start = str(start)
        # The first candidate: the base configuration's values (SSUP's fitted ones, or their
        # defaults, where the base is silent), moved into the search's range where outside it.
        self.start_from = start
        self.start = {p: _within(BOUNDS_ALL[p], first[p]) for p in self.params}
        self.humans_path = Path(humans)
        self.people = read_people(self.humans_path)
        self.plan = {
            "agent": agent,
            "params": {p: BOUNDS_ALL[p].record() for p in self.params},
            "fidelities": list(self.fidelities),
            "eta": eta,
            "seed": self.seed,
            "base": self.base,
            "attempts": attempts,
            "levels": {t: lv.content_hash() for t, lv in self.levels},
            "people_sha256": _sha(self.humans_path),
        }

    # ----- the objective ---------------------------------------------------------------------
    def config(self, params: dict[str, Any]) -> dict[str, Any]:
        """The agent's configuration for a candidate's parameters."""
        return {**self.base, **params}

    def play(self, path: Path, params: dict[str, Any], runs: int) -> None:
        """Extend the candidate's run file to ``runs`` runs per level (nothing played twice)."""
        path.parent.mkdir(parents=True, exist_ok=True)
        run_sweep(self.agent, self.levels, runs, path, config=self.config(params), seed=self.seed,
                  attempts=self.attempts, executor=self.executor, resume=True)  # fmt: skip

    def score(self, path: Path, runs: int, replicates: int = 0) -> Any:
        """The candidate's Table 1 row against people on its first ``runs`` runs per level."""
        from ..analysis.loading import read_runs
        from ..analysis.metrics import compare

        data = read_runs(path, name=path.stem, first=runs)
        levels = [t for t, _ in self.levels]
        return compare(self.people, [data], replicates=replicates, levels=levels).models[0]

    def trial_file(self, number: int) -> Path:
        """Candidate ``number``'s run file."""
        return self.out / "trials" / f"t{number:04d}.csv"

    def on(self, levels: Sequence[tuple[str, Level]], out: str | Path) -> Search:
        """The same search (agent, parameters, fidelities, seed, people) on other levels, in ``out``."""
        return Search(self.agent, levels, self.humans_path, out, params=self.params, fidelities=self.fidelities,
                      eta=self.eta, seed=self.seed, base=self.base, attempts=self.attempts,
                      executor=self.executor, start=self.start_from)  # fmt: skip


def _optuna() -> Any:
    try:
        import optuna
    except ImportError as e:
        raise FitError(f"vtools fit needs the fit extra (optuna): {e}") from None
    optuna.logging.set_verbosity(logging.WARNING)
    return optuna


def _distributions(search: Search) -> dict[str, Any]:
    optuna = _optuna()
    out = {}
    for name in search.params:
        b = BOUNDS_ALL[name]
        if b.choices is not None:
            out[name] = optuna.distributions.CategoricalDistribution(b.choices)
        elif b.integer:
            out[name] = optuna.distributions.IntDistribution(int(b.low), int(b.high), log=b.log)
        else:
            out[name] = optuna.distributions.FloatDistribution(b.low, b.high, log=b.log)
    return out


def _open(search: Search, resume: bool) -> Any:
    optuna = _optuna()
    plan_file = search.out / "plan.json"
    if plan_file.exists():
        if not resume:
            raise FitError(
                f"{search.out} holds a search already; pass --resume to continue it, or choose another folder"
            )
        old = json.loads(plan_file.read_text())
        old.pop("start", None)  # a record of where it began, not a condition (the study holds it)
        if old != search.plan:
            diff = sorted(k for k in search.plan if old.get(k) != search.plan[k])
            raise FitError(f"{search.out}: cannot resume a different search (differs in {diff}; see plan.json)")
    else:
        search.out.mkdir(parents=True, exist_ok=True)
        plan_file.write_text(json.dumps({**search.plan, "start": search.start}, indent=1) + "\n")
    storage = f"sqlite:///{(search.out / 'study.db').resolve()}"
    return optuna.create_study(storage=storage, study_name="fit", direction="minimize", load_if_exists=True)


def _promoted(study: Any, runs: int, number: int, value: float, eta: int) -> bool:
    """Successive halving: ``value`` (candidate ``number``'s at ``runs``) is among the best
    ``max(1, n // eta)`` of the n candidates scored at that fidelity so far (ties: lower number)."""
    seen = sorted(
        (t.intermediate_values[runs], t.number)
        for t in study.get_trials(deepcopy=False)
        if runs in t.intermediate_values and t.number != number
    )
    seen = sorted([*seen, (value, number)])
    return seen.index((value, number)) < max(1, len(seen) // eta)


def _evaluate(search: Search, study: Any, trial: Any, params: dict[str, Any]) -> None:
    optuna = _optuna()
    path = search.trial_file(trial.number)
    for k, runs in enumerate(search.fidelities):
        try:
            search.play(path, params, runs)
        except AgentError as e:
            # A configuration that cannot play a level (e.g. a prior too narrow to find a legal
            # placement) is no candidate: recorded as unplayable, with why, and the search goes on.
            trial.set_user_attr("unplayable", str(e))
            study.tell(trial.number, state=optuna.trial.TrialState.FAIL)
            return
        row = search.score(path, runs)
        if runs not in trial.storage.get_trial(trial._trial_id).intermediate_values:
            trial.report(row.total_abcs, runs)
            trial.set_user_attr(f"rmse_{runs}", [row.attempt_rmse, row.accuracy_rmse])
        last = k == len(search.fidelities) - 1
        if not last and not _promoted(study, runs, trial.number, row.total_abcs, search.eta):
            study.tell(trial.number, state=optuna.trial.TrialState.PRUNED)
            return
    study.tell(trial.number, row.total_abcs)


def candidates(study: Any, fidelities: Sequence[int]) -> list[Candidate]:
    """The finished candidates of a study, in order."""
    optuna = _optuna()
    states = optuna.trial.TrialState
    out = []
    for t in study.get_trials(deepcopy=False, states=(states.COMPLETE, states.PRUNED, states.FAIL)):
        if t.state == states.FAIL and "unplayable" not in t.user_attrs:
            continue  # dropped before it played (run_search)
        scores = {int(r): float(v) for r, v in sorted(t.intermediate_values.items())}
        rmse = {int(r): tuple(t.user_attrs.get(f"rmse_{r}", (math.nan, math.nan))) for r in scores}
        state = {states.COMPLETE: "complete", states.PRUNED: "pruned", states.FAIL: "unplayable"}[t.state]
        why, repeat = t.user_attrs.get("unplayable", ""), t.user_attrs.get("duplicate_of")
        out.append(Candidate(t.number, dict(t.params), state, scores, rmse, why, repeat))
    return out


def run_search(
    search: Search,
    budget: int,
    *,
    resume: bool = False,
    progress: Callable[[int, int, Candidate | None], None] | None = None,
) -> FitResult:
    """Run (or resume) the search until ``budget`` distinct candidates are finished; the result (its
    records and plots are written by :func:`.fit_outputs.write_outputs`)."""
    optuna = _optuna()
    if isinstance(budget, bool) or not isinstance(budget, int) or budget < 1:
        raise FitError(f"the budget is a number of candidates >= 1, got {budget!r}")
    study = _open(search, resume)
    dists = _distributions(search)
    # A candidate the last session was playing when it stopped: finish it (its runs resume);
    # one stopped before its parameters were stored never played: it is dropped.
    for t in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,)):
        if set(t.params) != set(search.params):
            study.tell(t.number, state=optuna.trial.TrialState.FAIL)
            continue
        _evaluate(search, study, optuna.trial.Trial(study, t._trial_id), dict(t.params))
    finished = lambda: candidates(study, search.fidelities)  # noqa: E731
    new = lambda done: [c for c in done if c.duplicate_of is None]  # noqa: E731
    # Repeated proposals are answered from the record and do not count towards the budget; a
    # space with fewer distinct points than the budget ends the search after `budget` repeats.
    while len(new(done := finished())) < budget and len(done) - len(new(done)) < budget:
        if progress:
            progress(len(new(done)), budget, _best(done))
        # Seeded by how many candidates are finished, so the suggestion depends on the history only.
        study.sampler = optuna.samplers.TPESampler(
            seed=int(np.random.SeedSequence([search.seed, len(done)]).generate_state(1)[0]),
            n_startup_trials=STARTUP,
            multivariate=True,
        )
        if not study.get_trials(deepcopy=False):
            study.enqueue_trial(search.start)  # the first candidate: the configuration the search starts from
        trial = study.ask(dists)
        seen = next((c for c in done if c.params == trial.params and c.duplicate_of is None), None)
        if seen is not None:
            _repeat(study, trial, seen)
        else:
            _evaluate(search, study, trial, dict(trial.params))
    done = finished()
    if progress:
        progress(len(new(done)), budget, _best(done))
    best = _best(done)
    if best is None:
        why = next((f" (candidate {c.number} was unplayable: {c.why})" for c in done if c.why), "")
        raise FitError(f"no candidate reached the highest fidelity: raise the budget{why}")
    config = resolved(make_agent(search.agent, search.config(best.params)))
    return FitResult(search.out, done, best, config)


def _repeat(study: Any, trial: Any, seen: Candidate) -> None:
    """A proposal equal to candidate ``seen``: its record, copied (common random numbers make
    a replay play the same runs), so integer-heavy spaces cost nothing for a repeat."""
    optuna = _optuna()
    trial.set_user_attr("duplicate_of", seen.number)
    for runs, value in seen.scores.items():
        trial.report(value, runs)
        trial.set_user_attr(f"rmse_{runs}", list(seen.rmse[runs]))
    if seen.state == "complete":
        study.tell(trial.number, seen.value)
    elif seen.state == "pruned":
        study.tell(trial.number, state=optuna.trial.TrialState.PRUNED)
    else:
        trial.set_user_attr("unplayable", seen.why)
        study.tell(trial.number, state=optuna.trial.TrialState.FAIL)


def _best(done: Sequence[Candidate]) -> Candidate | None:
    complete = [c for c in done if c.state == "complete" and c.duplicate_of is None]
    return min(complete, key=lambda c: (c.value, c.number)) if complete else None


def people_from_runs(runs: str | Path, out: str | Path) -> Path:
    """A people's file (FullGameSuccessData.csv format) made of a model's runs, one participant
    per run: for parameter recovery (fit the model to data it generated with known parameters).
    Each placement is 1 s after the last, well inside people's time limit."""
    df = pd.read_csv(runs)
    df = df.assign(order=np.arange(len(df)))
    df["AttemptNum"] = df.groupby(["Trial", "Idx"]).cumcount()
    people = pd.DataFrame(
        {
            "ID": "run" + df["Idx"].astype(str),
            "Trial": df["Trial"],
            "AttemptNum": df["AttemptNum"],
            "Tool": df["Tool"],
            "PosX": df["PosX"],
            "PosY": df["PosY"],
            "Time": (df["AttemptNum"] + 1) * 1000.0,
            "SuccessPlace": df["SuccessPlace"],
        }
    )
    people.to_csv(out, index=False)
    return Path(out)
