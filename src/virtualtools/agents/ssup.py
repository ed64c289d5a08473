"""Sample, Simulate, Update (SSUP): the paper's model of people in the Tools game (§3, S2,
Algorithm S1), with its three ablations (§3.2) as switches of the same agent.

Read it beside Algorithm S1; ``run_ssup`` follows it step by step. Every parameter is a field
of :class:`SSUPConfig`. Where this implementation chooses what the paper leaves open, or differs
from it (numbered; the config field in brackets):

1. Values the paper does not give: n_init, T, epsilon, alpha, sigma_x and sigma_y are not stated
   in the text (only shown in Fig. S2, which we do not have). The defaults below are our
   starting guesses, to be replaced by the fitted configuration [n_init, threshold, epsilon,
   learning_rate, sigma_x, sigma_y]. n_sims = 4 and n_iters = 5 are the paper's (§3.1.2); the
   noise magnitudes 0.2/0.2 are the original code's (ORIGINAL-SEMANTICS §9).
2. Prior (S2.1): the object's y is the centre of its bounding box; the x tails are full normals
   centred on the box's edges, as written. "Truncated by the legal lowest and highest
   positions" is read from the published runs (prior.py): y is clipped to the tool's range in
   the world, and an illegal draw is moved down under what it overlaps rather than drawn again
   (which puts the published point masses, e.g. 52 % of Prior + Simulator's Bridge placements
   of obj1 at exactly y = 48 or 62, where they are).
3. Policy (S2.3): the paper counts 2 + 6 parameters (tool weights and a position per tool). We
   also learn each Gaussian's log-sd per axis, initialised from the spread of that tool's n_init
   points, so that the policy can narrow onto a solution; the update is Eq. 2 with the Fisher
   scaling described in policy.py (alpha is then a step size, not in px^2).
4. When the policy is updated: Algorithm S1 updates inside "if acting". We update then, in this
   order: on the imagined actions since the last placement ("learning from thoughts", §3.1.3),
   on the real action with its observed reward, and on the counterfactual actions. The policy is
   therefore fixed while the model thinks, so one step's n_iters proposals and the seeds of
   their simulations are drawn together. With a parallel executor they are simulated in one
   ``simulate_many`` batch (proposals after the one acted on are wasted work); otherwise one
   proposal at a time, which wastes nothing (an engine request costs ~0.3 ms, a simulation
   5-50 ms). Both give the same run; only proposals considered count as imagined simulations.
5. "Best action simulated so far which has not been tried" ranges over every imagined action of
   the run: the initial points, the proposals and the counterfactuals (the published runs retry
   a tried position with another tool, which this produces).
6. Counterfactuals (S2.3.1) are simulated only where the other tool is legal at that position;
   they take n_sims noisy simulations each, like any imagined action.
7. Sampling from the policy keeps legal draws only (drawn again, in batches); after 8 batches
   with no legal draw the proposal comes from the prior instead.
8. Prior + Simulator (no updating, §3.2) follows the paper's rule: it imagines prior proposals
   and acts on one whose reward exceeds T, and after n_iters proposals without acting it takes
   "a random action", a fresh draw from the prior, not imagined. It has no policy, so it draws
   no initial points. (It used to take the best imagined action not yet tried, as the full
   model does; the published runs say otherwise: their first placement solves Falling_A in 29 %
   of runs, Unbox in 39 %, where the full model's solves 98 % and 78 %, and so did ours.)
9. Prior + Updating (no simulator) simulates only its initial points (n_init per tool). Its
   first placement is the best of them (S1's rule for an agent that has imagined n_iters
   proposals without acting: it can imagine none); thereafter it places every proposal and
   updates on its observed reward. The published runs show the first: their first placement
   succeeds as often as the full model's (Bridge 41 % against 42 %, Falling_A 97 % against 98 %).
10. A proposal is acted on when its mean imagined reward exceeds T (strictly, as in S1).
11. "Not yet tried", as the published runs have it [retry_counterfactuals]: the published SSUP
    places an action it has already tried in 21 % of its later placements (never the one it
    has just tried), 18 % at the position it has just tried with another tool, though S1 says
    "not yet tried". That is what happens when imagining the counterfactuals of a placement
    makes a tried action at that position a candidate again, with its new imagined reward.
    Off: S1 as written (a tried action is never a candidate again).
"""

from __future__ import annotations

import json
import numbers
from collections.abc import Callable
from dataclasses import asdict, dataclass, fields, replace
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

from ..world import Level, NoiseModel, Outcome, check_many, simulate_many
from ..world.executors import resolve_executor
from ..world.reward import baseline_distance, reward
from .base import AgentError, Environment, sim_seeds
from .policy import MixturePolicy
from .prior import ObjectPrior, UniformPrior

Action = tuple[str, tuple[float, float]]
# Learning the internal model from an observed failure: (action, real outcome with its path)
# -> (the level to simulate on from now on, imagined simulations the learning cost).
Learner = Callable[[Action, Outcome], tuple[Level, int]]
# What a run thought, for ``vtools explain`` (agents/explain.py): trace(kind, **data) is called with
# "init", "policy", "proposal", "place" and "counterfactual" events; it changes nothing in the run.
Trace = Callable[..., None]
POLICY_ROUNDS = 8  # batches of policy draws before a proposal falls back to the prior (note 7)
FITTED_FILE = Path(__file__).with_name("ssup_fitted.json")  # the configuration fitted to people


@dataclass(frozen=True)
class SSUPConfig:
    """SSUP's ten parameters (S5) and the ablation switches (§3.2)."""

    n_init: int = 3
    """S2.1 n_initial: prior samples per tool that initialise the policy (not given; note 1)."""
    n_sims: int = 4
    """§3.1.2, S2.2: noisy simulations per imagined action (the paper's 4)."""
    n_iters: int = 5
    """§3.1.2, S2.3: proposals considered without acting before taking the best one (paper: 5)."""
    threshold: float = 0.7
    """S2.3 T: act when the mean imagined reward exceeds it (not given; note 1)."""
    epsilon: float = 0.2
    """S2.3: probability of proposing from the prior instead of the policy (not given; note 1)."""
    learning_rate: float = 0.5
    """S2.3 Eq. 2 alpha, a step size under the Fisher scaling of policy.py (not given; notes 1, 3)."""
    sigma_x: float = 20.0
    """S2.1: width (px) of the prior's Gaussian tails beside an object's box (not given; note 1)."""
    sigma_y: float = 200.0
    """S2.1: sd (px) of the prior's y around an object, "relatively uniform" (not given; note 1)."""
    noise_direction: float = 0.2
    """S2.2 sigma_phi: sd (rad) of the collision-direction noise (original code's default)."""
    noise_elasticity: float = 0.2
    """S2.2 sigma_e: sd of the collision-elasticity noise (original code's default)."""
    prior: str = "object"
    """"object" (S2.1) or "uniform" (Simulator + Updating ablation)."""
    use_simulator: bool = True
    """False: Prior + Updating ablation (only the initial points are simulated; note 9)."""
    use_update: bool = True
    """False: Prior + Simulator ablation (no policy: proposals from the prior, a random action
    after n_iters; note 8)."""
    counterfactual: bool = True
    """S2.3.1: after each placement, imagine the other tools at the same position."""
    retry_counterfactuals: bool = False
    """A tried action imagined again as a counterfactual is a candidate for the best untried
    action again, as in the published runs (note 11); False: never, as S1 is written."""

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            want = {"int": int, "float": numbers.Real, "bool": bool, "str": str}[str(f.type)]
            if isinstance(v, bool) != (want is bool) or not isinstance(v, want):
                raise AgentError(f"SSUPConfig.{f.name} must be of type {f.type}, got {v!r}")
        for name in ("n_init", "n_sims", "n_iters"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise AgentError(f"SSUPConfig.{name} must be a positive integer, got {v!r}")
        if not 0 <= self.epsilon <= 1:
            raise AgentError(f"SSUPConfig.epsilon must lie in [0, 1], got {self.epsilon!r}")
        for name in ("learning_rate", "sigma_x", "sigma_y"):
            if not getattr(self, name) > 0:
                raise AgentError(f"SSUPConfig.{name} must be positive, got {getattr(self, name)!r}")
        if self.prior not in ("object", "uniform"):
            raise AgentError(f"SSUPConfig.prior is 'object' or 'uniform', got {self.prior!r}")

    @classmethod
    def from_dict(cls, d: dict[str, Any], source: str = "config") -> SSUPConfig:
        """A configuration from a mapping; unknown keys are refused by name."""
        known = {f.name for f in fields(cls)}
        extra = sorted(set(d) - known)
        if extra:
            raise AgentError(f"{source}: unknown SSUP parameter(s) {extra}; known: {sorted(known)}")
        return cls(**d)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def fitted(cls) -> SSUPConfig:
        """The configuration fitted to people on the paper's 20 levels (``ssup_fitted.json``;
        the search that chose it is recorded there and in docs/fitting.md)."""
        return _fitted()


@cache
def _fitted() -> SSUPConfig:
    return SSUPConfig.from_dict(json.loads(FITTED_FILE.read_text())["parameters"], FITTED_FILE.name)


# The ablations of §3.2 as switches of the full model.
VARIANTS = {
    "ssup": {},
    "prior_sim": {"use_update": False},
    "prior_update": {"use_simulator": False},
    "sim_update": {"prior": "uniform"},
}


def variant(name: str, base: SSUPConfig | None = None) -> SSUPConfig:
    """The configuration of SSUP or one of its ablations, from ``base`` (the fitted parameters)."""
    if name not in VARIANTS:
        raise AgentError(f"unknown SSUP variant {name!r}; use one of {sorted(VARIANTS)}")
    return replace(base or SSUPConfig.fitted(), **VARIANTS[name])


class SSUP:
    """The agent: ``play`` runs Algorithm S1 in an environment."""

    def __init__(self, config: SSUPConfig | None = None, executor: Any = None):
        self.config = config or SSUPConfig.fitted()
        self.executor = executor

    def play(self, env: Environment, rng: np.random.Generator) -> None:
        run_ssup(env, self.config, rng, executor=self.executor)


def run_ssup(
    env: Environment,
    cfg: SSUPConfig,
    rng: np.random.Generator,
    *,
    executor: Any = None,
    learn: Learner | None = None,
    trace: Trace | None = None,
) -> None:
    """Algorithm S1 on ``env.level`` until solved or out of attempts. ``executor`` runs the
    imagined simulations (this process by default); it changes the speed, never the run.
    ``trace`` is told what the model imagines, places and learns (``Trace``).

    ``learn`` (the parameter-tuning model, paramtune.py) is called after every failed
    placement that leaves attempts; the level it returns replaces the internal model's level
    for every later imagined simulation (legality is always the real level's)."""
    note: Trace = trace or (lambda kind, **data: None)
    level: Level = env.level
    sim_level = level  # what the internal model simulates (changed only by ``learn``)
    tools = level.tool_order
    prior = ObjectPrior(level, cfg.sigma_x, cfg.sigma_y) if cfg.prior == "object" else UniformPrior(level)
    noise = NoiseModel(collision_direction=cfg.noise_direction, collision_elasticity=cfg.noise_elasticity)
    base_d = baseline_distance(level, noise)
    used = 0  # imagined simulations so far
    memory: dict[Action, float] = {}  # every imagined action and its mean imagined reward
    tried: set[Action] = set()

    ex = resolve_executor(executor)
    speculate = getattr(ex, "workers", 1) > 1

    def imagine(actions: list[Action], seeds: list[int] | None = None) -> list[float]:
        """Mean normalised reward of each action over n_sims noisy simulations, in one batch."""
        if not actions:
            return []
        batch = [a for a in actions for _ in range(cfg.n_sims)]
        seeds = sim_seeds(rng, len(batch)) if seeds is None else seeds
        outs = simulate_many(sim_level, batch, noise, seeds=seeds, final_state=False, executor=ex)
        r = np.array([reward(sim_level, o, base_d) for o in outs]).reshape(len(actions), cfg.n_sims)
        return [float(v) for v in r.mean(axis=1)]

    # Sample n_init points from the prior for each tool; simulate them for noisy rewards.
    # (Prior + Simulator has no policy to initialise, so it draws none; note 8.)
    init: list[Action] = []
    if cfg.use_update:
        init = [(t, (float(x), float(y))) for t in tools for x, y in prior.sample(t, cfg.n_init, rng)]
    r_init = imagine(init)
    used += len(init) * cfg.n_sims
    memory.update(zip(init, r_init))
    note("init", actions=init, rewards=r_init)
    # Initialise the policy from those points, then a policy-gradient step on them.
    policy = None
    if cfg.use_update:
        points = {t: np.array([p for tt, p in init if tt == t]) for t in tools}
        policy = MixturePolicy.from_points(points, level.world.dims)
        policy.update(init, r_init, cfg.learning_rate)
        note("policy", when="start", policy=policy.snapshot())

    def best_untried() -> Action | None:
        """The best imagined action not yet tried (the earliest of equals)."""
        untried = [(r, -i, a) for i, (a, r) in enumerate(memory.items()) if a not in tried]
        return max(untried, key=lambda u: u[:2])[2] if untried else None

    def propose(n: int) -> list[Action]:
        """n proposals: each from the prior with probability epsilon (always, without
        updating), else from the policy, legal draws only."""
        from_prior = rng.random(n) < (cfg.epsilon if cfg.use_update else 1.0)
        out: list[Action | None] = [None] * n
        for i, a in zip(np.flatnonzero(from_prior), prior.sample_actions(int(from_prior.sum()), rng)):
            out[i] = a
        need = list(np.flatnonzero(~from_prior))
        for _ in range(POLICY_ROUNDS):
            if not need:
                break
            draws = policy.sample(rng, max(16, 2 * len(need)))
            legal = [a for a, c in zip(draws, check_many(level, draws)) if c.legal]
            for i, a in zip(list(need), legal):
                out[i] = a
                need.remove(i)
        for i, a in zip(need, prior.sample_actions(len(need), rng)):  # note 7
            out[i] = a
        return out  # type: ignore[return-value]

    def act(a: Action, thoughts: list[tuple[Action, float]], why: str) -> None:
        """Try a in the world; if it fails, imagine the other tools there and update."""
        nonlocal used, sim_level, base_d
        out, r = env.act(a[0], a[1], simulations=used)
        note("place", action=a, reward=r, success=bool(out.success), outcome=out, why=why, simulations=used)
        tried.add(a)
        if out.success or env.done:
            return
        if learn is not None:  # refit the simulator to what was seen, then plan with it
            sim_level, cost = learn(a, out)
            used += cost
            base_d = baseline_distance(sim_level, noise)
        # Simulate the other two tools at the same position (S2.3.1) ...
        cf: list[tuple[Action, float]] = []
        if cfg.use_simulator and cfg.use_update and cfg.counterfactual:
            others = [(t, a[1]) for t in tools if t != a[0]]
            others = [o for o, c in zip(others, check_many(level, others)) if c.legal]
            r_cf = imagine(others)
            used += len(others) * cfg.n_sims
            memory.update(zip(others, r_cf))
            if cfg.retry_counterfactuals:  # note 11
                tried.difference_update(others)
            cf = list(zip(others, r_cf))
            note("counterfactual", actions=others, rewards=r_cf)
        # ... and update the policy on the thoughts, the real action and those (note 4).
        if cfg.use_update:
            updates = thoughts + [(a, r)] + cf
            policy.update([u for u, _ in updates], [v for _, v in updates], cfg.learning_rate)
            note("policy", when="after", policy=policy.snapshot())

    while not env.done:
        if not cfg.use_simulator:
            # Prior + Updating: the best initial point first, then every proposal is tried in
            # the world (note 9).
            first = best_untried() if not tried else None
            act(first or propose(1)[0], [], "the best initial point" if first else "a policy draw")
            continue
        # Sample up to n_iters proposals, epsilon-greedy between prior and policy; estimate
        # each one's noisy reward with the internal model (the policy is fixed until the next
        # placement, note 4).
        proposals = propose(cfg.n_iters)
        seeds = sim_seeds(rng, cfg.n_iters * cfg.n_sims)
        ahead = imagine(proposals, seeds) if speculate else None
        thoughts: list[tuple[Action, float]] = []
        chosen = None
        for j, a in enumerate(proposals):
            own = seeds[j * cfg.n_sims : (j + 1) * cfg.n_sims]
            r = ahead[j] if ahead is not None else imagine([a], own)[0]
            used += cfg.n_sims
            memory.setdefault(a, r)
            thoughts.append((a, r))
            note("proposal", action=a, reward=r)
            if r > cfg.threshold:  # good enough: try it
                chosen = a
                break
        why = f"imagined reward over T = {cfg.threshold:g}"
        if chosen is None and not cfg.use_update:  # Prior + Simulator: a random action (note 8)
            chosen, why = prior.sample_actions(1, rng)[0], "a random prior action"
        elif chosen is None:  # n_iters proposals without acting: best imagined action not yet tried
            best = best_untried()
            chosen, why = (best, "the best imagined action not yet tried") if best else (propose(1)[0], "a proposal")
        act(chosen, thoughts, why)
