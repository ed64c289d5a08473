"""Physical parameter tuning (paper §3.2 "Physical parameter tuning", S4): the Prior + Simulator
model whose simulator learns the objects' properties from what it sees.

After every failed placement the model infers psi -- the density, friction and elasticity of
each dynamic object of the level -- from the observed path by Metropolis-Hastings, and plans the
next placements with the posterior mean. As S4 states:

* prior: per property a Gaussian at the level's own ("true") value, variance 0.025;
* proposal: per property a Gaussian of variance 0.02 at the current value, truncated to the
  values the engine accepts (density [MIN_DENSITY, MAX_DENSITY], friction [0, MAX_FRICTION],
  elasticity [0, 1]); the Hastings ratio corrects for the truncation;
* 5 chains of 20 iterations, the first 5 of each discarded (burn-in); the estimate is the mean
  of the kept samples of all chains;
* likelihood: the observed path of every dynamic body (the placed tool too) at 50 evenly
  spaced times of the 20 s run; from 20 noisy simulations of the same action under psi, a
  Gaussian per body, time and axis; the product over bodies, times and axes;
* each observation's chains start from the previous observation's estimate.

Where this implementation chooses what S4 leaves open:

1. psi is per dynamic object, not per object class: the level format has no classes (each
   object is named and carries its own material), the likelihood is per object, and the
   objects that matter in a level (the ball, the key block) are one of a kind. The placed
   tool's material is the world default and is not inferred (a new body every time).
2. The 50 times are 0.4, 0.8, ..., 20 s (the path's 0.1 s grid; t = 0 is known exactly). A run
   that ends before 20 s (a success, or every body at rest) holds its last pose.
3. Each Gaussian's sd has a floor, ``min_sd`` px (default 5): before the first collision all
   noisy simulations agree exactly and a zero sd would make any difference impossible.
4. The likelihood of a chain's current psi is not re-estimated each iteration (pseudo-marginal
   MH: the estimate is kept with the state).
5. The simulations the inference costs count as imagined simulations of the run.
6. The decision rule is Prior + Simulator's (ssup.py, note 8): act on a proposal whose imagined
   reward, under the current psi, exceeds T, else on a random prior draw after n_iters.

All the chains' simulations of one iteration (chains x 20) run as one batch on the executor.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import asdict, dataclass, fields
from typing import Any

import numpy as np

from ..portable import log, ndtr, ndtri
from ..world import Level, NoiseModel, Path, simulate_many
from ..world.executors import resolve_executor
from ..world.limits import MAX_DENSITY, MAX_ELASTICITY, MAX_FRICTION, MIN_DENSITY
from .base import AgentError, Environment, sim_seeds
from .ssup import SSUPConfig, run_ssup, variant

PROPERTIES = ("density", "friction", "elasticity")
BOUNDS = {"density": (MIN_DENSITY, MAX_DENSITY), "friction": (0.0, MAX_FRICTION), "elasticity": (0.0, MAX_ELASTICITY)}
Key = tuple[str, str]  # (object name, property)


@dataclass(frozen=True)
class TuneConfig:
    """The inference's settings (S4); field names are distinct from SSUPConfig's."""

    mh_chains: int = 5
    """S4: Metropolis-Hastings chains."""
    mh_iterations: int = 20
    """S4: iterations per chain, burn-in included."""
    mh_burn_in: int = 5
    """S4: first iterations of each chain left out of the estimate."""
    mh_sims: int = 20
    """S4: noisy simulations per psi for the likelihood."""
    mh_times: int = 50
    """S4: evenly spaced times of the observed path in the likelihood (note 2)."""
    horizon: float = 20.0
    """S4: world seconds of the observed path."""
    prior_var: float = 0.025
    """S4: variance of the Gaussian prior of each property."""
    proposal_var: float = 0.02
    """S4: variance of the truncated-Gaussian proposal of each property."""
    min_sd: float = 5.0
    """px: floor on the likelihood's Gaussian sd (not in S4; note 3)."""
    properties: tuple[str, ...] = PROPERTIES
    """Which properties of each dynamic object are inferred (S4: all three)."""

    def __post_init__(self) -> None:
        for name in ("mh_chains", "mh_iterations", "mh_sims", "mh_times"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise AgentError(f"TuneConfig.{name} must be a positive integer, got {v!r}")
        b = self.mh_burn_in
        if isinstance(b, bool) or not isinstance(b, int) or not 0 <= b < self.mh_iterations:
            raise AgentError(f"TuneConfig.mh_burn_in must be an integer in [0, mh_iterations), got {b!r}")
        for name in ("horizon", "prior_var", "proposal_var", "min_sd"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, numbers.Real) or not (math.isfinite(v) and v > 0):
                raise AgentError(f"TuneConfig.{name} must be a positive number, got {v!r}")
        props = tuple(self.properties)
        if not props or any(p not in PROPERTIES for p in props) or len(set(props)) != len(props):
            raise AgentError(f"TuneConfig.properties must be distinct names from {PROPERTIES}, got {props!r}")
        object.__setattr__(self, "properties", props)

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["properties"] = list(self.properties)
        return d


TUNE_FIELDS = {f.name for f in fields(TuneConfig)}


def split_config(d: dict[str, Any], source: str = "config") -> tuple[SSUPConfig, TuneConfig]:
    """A flat table of parameters as (SSUP's, the inference's); unknown keys are refused. The
    SSUP parameters not given are the fitted ones (``SSUPConfig.fitted()``)."""
    tune = {k: v for k, v in d.items() if k in TUNE_FIELDS}
    if isinstance(tune.get("properties"), list):
        tune["properties"] = tuple(tune["properties"])
    # SSUP's parameters not given keep their fitted values, as for the other agents.
    given = {k: v for k, v in d.items() if k not in TUNE_FIELDS}
    base = SSUPConfig.from_dict(SSUPConfig.fitted().to_dict() | given, source)
    return base, TuneConfig(**tune)


# ----- psi: which properties, their values in a level, a level with other values ------------
def psi_keys(level: Level, properties: tuple[str, ...] = PROPERTIES) -> list[Key]:
    """(object, property) for every inferred property of every dynamic object, in file order."""
    return [(name, p) for name in level.dynamic_objects() for p in properties]


def psi_values(level: Level, keys: list[Key]) -> np.ndarray:
    """The values of ``keys`` in ``level`` (an object that omits one has the world default)."""
    defaults = level.world.material_defaults()
    out = []
    for name, p in keys:
        v = getattr(level.objects[name], p)
        out.append(defaults[p] if v is None else float(v))
    return np.array(out, dtype=float)


def with_psi(level: Level, keys: list[Key], values: np.ndarray) -> Level:
    """``level`` with the properties ``keys`` set to ``values``."""
    objs = dict(level.objects)
    for (name, p), v in zip(keys, values, strict=True):
        objs[name] = objs[name].replace(**{p: float(v)})
    return level.replace(objects=objs)


def _bounds(keys: list[Key]) -> tuple[np.ndarray, np.ndarray]:
    lo = np.array([BOUNDS[p][0] for _, p in keys])
    hi = np.array([BOUNDS[p][1] for _, p in keys])
    return lo, hi


# ----- the likelihood -----------------------------------------------------------------------
def time_indices(cfg: TuneConfig, dt: float) -> np.ndarray:
    """Path sample indices of the ``mh_times`` evenly spaced times in (0, horizon] (note 2)."""
    t = cfg.horizon * np.arange(1, cfg.mh_times + 1) / cfg.mh_times
    return np.rint(t / dt).astype(int)


def positions(path: Path, names: list[str], idx: np.ndarray) -> np.ndarray:
    """(bodies, times, 2): each body's position at path samples ``idx``; a path that ended
    earlier holds its last pose (note 2)."""
    out = np.empty((len(names), len(idx), 2))
    for i, n in enumerate(names):
        xy = path.positions(n)
        out[i] = xy[np.minimum(idx, len(xy) - 1)]
    return out


def log_likelihood(observed: np.ndarray, sims: np.ndarray, min_sd: float) -> float:
    """log P(observed | psi), Eq. 4: ``sims`` (n_sims, bodies, times, 2) give a Gaussian per
    body, time and axis; ``observed`` is (bodies, times, 2)."""
    mu = sims.mean(axis=0)
    sd = np.maximum(sims.std(axis=0), min_sd)
    z = (observed - mu) / sd
    half_log_2pi = 0.9189385332046727  # 0.5 log(2 pi), a constant rather than a libm call
    return float(np.sum(-0.5 * z * z - log(sd) - half_log_2pi))


def _paths_job(job: tuple[Level, tuple, NoiseModel, list[int], float]) -> list[Path]:
    """One psi's noisy simulations of the action (in whichever process runs it)."""
    level, action, noise, seeds, horizon = job
    outs = simulate_many(
        level, [action] * len(seeds), noise, seeds=seeds, path=True, final_state=False, max_time=horizon
    )
    return [o.path for o in outs]


class Likelihood:
    """log P(observed path | psi) for many psi at once: one batch of simulations per call."""

    def __init__(
        self,
        level: Level,
        action: tuple[str, tuple[float, float]],
        observed: Path,
        keys: list[Key],
        cfg: TuneConfig,
        noise: NoiseModel,
        executor: Any = None,
    ):
        self.level, self.action, self.keys, self.cfg, self.noise = level, action, keys, cfg, noise
        self.names = list(observed.states)
        self.idx = time_indices(cfg, observed.dt)
        self.observed = positions(observed, self.names, self.idx)
        self.ex = resolve_executor(executor)
        self.simulations = 0

    def __call__(self, psis: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """One log-likelihood per row of ``psis``; seeds drawn from ``rng``."""
        jobs = [
            (
                with_psi(self.level, self.keys, psi),
                self.action,
                self.noise,
                sim_seeds(rng, self.cfg.mh_sims),
                self.cfg.horizon,
            )
            for psi in psis
        ]
        out = []
        for paths in self.ex.map(_paths_job, jobs):
            sims = np.stack([positions(p, self.names, self.idx) for p in paths])
            out.append(log_likelihood(self.observed, sims, self.cfg.min_sd))
        self.simulations += len(jobs) * self.cfg.mh_sims
        return np.array(out)


# ----- Metropolis-Hastings ------------------------------------------------------------------
def _log_mass(mu: np.ndarray, sd: float, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """log of the mass of N(mu, sd) inside [lo, hi], per coordinate."""
    return log(np.maximum(ndtr((hi - mu) / sd) - ndtr((lo - mu) / sd), 1e-300))


def propose(x: np.ndarray, sd: float, lo: np.ndarray, hi: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A draw per coordinate from N(x, sd) truncated to [lo, hi] (inverse CDF)."""
    a, b = ndtr((lo - x) / sd), ndtr((hi - x) / sd)
    u = rng.uniform(a, b)
    return np.clip(x + sd * ndtri(np.clip(u, 1e-300, 1 - 1e-16)), lo, hi)


@dataclass(frozen=True)
class Posterior:
    """What one inference gives: the estimate, the kept samples and their acceptance."""

    keys: list[Key]
    mean: np.ndarray  # the estimate: the mean of the kept samples
    samples: np.ndarray  # (chains, kept iterations, len(keys))
    acceptance: float  # fraction of proposals accepted
    simulations: int  # noisy simulations the inference ran


def infer(
    likelihood: Likelihood,
    truth: np.ndarray,
    start: np.ndarray,
    cfg: TuneConfig,
    rng: np.random.Generator,
) -> Posterior:
    """S4's Metropolis-Hastings: ``mh_chains`` chains from ``start``, prior N(truth, prior_var)
    per property, truncated-Gaussian proposals; each iteration's chains are one batch."""
    keys = likelihood.keys
    lo, hi = _bounds(keys)
    psd, qsd = math.sqrt(cfg.prior_var), math.sqrt(cfg.proposal_var)

    def log_prior(x: np.ndarray) -> np.ndarray:
        return -0.5 * np.sum(((x - truth) / psd) ** 2, axis=-1)

    x = np.tile(np.clip(start, lo, hi), (cfg.mh_chains, 1))
    ll = likelihood(x, rng)
    lp = log_prior(x)
    kept, accepted = [], 0
    for it in range(cfg.mh_iterations):
        y = propose(x, qsd, lo, hi, rng)
        ll_y, lp_y = likelihood(y, rng), log_prior(y)
        # q(x | y) / q(y | x) for truncated Gaussians: the ratio of their masses, Z(x) / Z(y).
        log_q = np.sum(_log_mass(x, qsd, lo, hi) - _log_mass(y, qsd, lo, hi), axis=-1)
        ok = log(rng.random(cfg.mh_chains)) < (ll_y + lp_y) - (ll + lp) + log_q
        x, ll, lp = np.where(ok[:, None], y, x), np.where(ok, ll_y, ll), np.where(ok, lp_y, lp)
        accepted += int(ok.sum())
        if it >= cfg.mh_burn_in:
            kept.append(x.copy())
    samples = np.stack(kept, axis=1)
    return Posterior(
        keys=keys,
        mean=samples.reshape(-1, len(keys)).mean(axis=0),
        samples=samples,
        acceptance=accepted / (cfg.mh_chains * cfg.mh_iterations),
        simulations=likelihood.simulations,
    )


# ----- the agent ----------------------------------------------------------------------------
class ParamTune:
    """The parameter-tuning model: Prior + Simulator (``use_update=False``) whose simulator's
    psi is refit by :func:`infer` after every failed placement."""

    def __init__(self, config: SSUPConfig | None = None, tune: TuneConfig | None = None, executor: Any = None):
        self.config = variant("prior_sim", config)  # None: the fitted parameters
        self.tune = tune or TuneConfig()
        self.executor = executor
        self.history: list[Posterior] = []  # the last run's inferences, in order

    def to_dict(self) -> dict[str, Any]:
        """Every parameter the agent runs with: SSUP's and the inference's."""
        return self.config.to_dict() | self.tune.to_dict()

    def play(self, env: Environment, rng: np.random.Generator) -> None:
        level, cfg = env.level, self.config
        keys = psi_keys(level, self.tune.properties)
        if not keys:
            raise AgentError(f"level {level.name!r} has no dynamic object whose properties could be tuned")
        truth = psi_values(level, keys)
        noise = NoiseModel(collision_direction=cfg.noise_direction, collision_elasticity=cfg.noise_elasticity)
        self.history = []
        estimate = truth

        def learn(action, outcome):
            nonlocal estimate
            lik = Likelihood(level, action, outcome.path, keys, self.tune, noise, self.executor)
            post = infer(lik, truth, estimate, self.tune, rng)
            self.history.append(post)
            estimate = post.mean
            return with_psi(level, keys, estimate), post.simulations

        # Only the refit's batches (chains x mh_sims) go to the executor: planning's batches are
        # n_sims (4) simulations, too small to gain from another process.
        run_ssup(env, cfg, rng, learn=learn)
