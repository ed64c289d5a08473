"""SSUP does what Algorithm S1 says, on a scripted scene: the simulator and the world are
replaced by scripts (legality stays the real rule), so every decision can be checked."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scenes import ball_on_shelf

import virtualtools.agents.base as base
import virtualtools.agents.ssup as ssup
from virtualtools.agents import SSUP, MixturePolicy, SSUPConfig, play, variant
from virtualtools.world import Outcome

SMALL = {"n_init": 2, "n_sims": 2, "n_iters": 4, "epsilon": 0.0}


class TwoWide:
    """An executor that claims two workers (so SSUP simulates a step's proposals in one batch,
    which the scripted checks read) but runs in this process."""

    workers = 2

    def map(self, fn, items):
        return map(fn, items)


def agent(cfg):
    return SSUP(cfg, executor=TwoWide())


class Script:
    """Imagined reward = score(tool, pos); the world succeeds where ``solves`` says."""

    def __init__(self, monkeypatch, score, solves=lambda t, p: False):
        self.calls: list[list] = []  # every batch of imagined simulations
        self.updates: list[tuple[list, list]] = []
        self.score, self.solves = score, solves

        def sim_many(level, actions, noise=None, seeds=None, **kw):
            assert noise is not None and len(seeds) == len(actions)  # imagined = noisy, seeded
            self.calls.append(list(actions))
            return [Outcome(True, False, 20.0, 100 * (1 - score(t, p))) for t, p in actions]

        def world(level, tool, pos, path=False):
            assert path  # the agent observes the path of a real placement
            return Outcome(True, solves(tool, pos), 20.0, 100 * (1 - score(tool, pos)))

        real_update = MixturePolicy.update

        def spy(pol, actions, rewards, lr):
            self.updates.append((list(actions), list(rewards)))
            real_update(pol, actions, rewards, lr)

        monkeypatch.setattr(ssup, "simulate_many", sim_many)
        monkeypatch.setattr(ssup, "baseline_distance", lambda level, noise: 100.0)
        monkeypatch.setattr(base, "simulate", world)
        monkeypatch.setattr(base, "reward", lambda level, out: 1.0 if out.success else 1 - out.min_distance / 100)
        monkeypatch.setattr(MixturePolicy, "update", spy)

    def real_reward(self, a):
        return 1.0 if self.solves(*a) else self.score(*a)


def _reference(script, attempts, cfg, cf=True):
    """Replays Algorithm S1's decisions from the imagined batches the agent asked for."""
    n = cfg.n_sims
    init = script.calls[0][::n]
    assert len(init) == 3 * cfg.n_init and {t for t, _ in init} == {"obj1", "obj2", "obj3"}
    memory = {a: script.score(*a) for a in init}
    tried, used, k = set(), len(init) * n, 1
    for att in attempts:
        proposals = script.calls[k][::n]
        assert len(script.calls[k]) == cfg.n_iters * n
        k += 1
        chosen = None
        for a in proposals:
            used += n
            memory.setdefault(a, script.score(*a))
            if script.score(*a) > cfg.threshold:
                chosen = a
                break
        if chosen is None:
            untried = [(r, -i, a) for i, (a, r) in enumerate(memory.items()) if a not in tried]
            chosen = max(untried, key=lambda u: u[:2])[2]
        assert (att.tool, att.position) == chosen
        assert att.simulations == used
        tried.add(chosen)
        if cf and not att.success and att is not attempts[-1]:
            others = script.calls[k]
            k += 1
            assert others[::n] == [(t, chosen[1]) for t in ("obj1", "obj2", "obj3") if t != chosen[0]]
            used += len(others)
            memory.update({a: script.score(*a) for a in others[::n]})
            if cfg.retry_counterfactuals:
                tried -= set(others[::n])
    assert k == len(script.calls)  # nothing else was imagined


def test_acts_on_the_first_proposal_over_the_threshold(monkeypatch):
    s = Script(monkeypatch, lambda t, p: 0.9 if t == "obj3" else 0.1)
    cfg = SSUPConfig(**SMALL, threshold=0.5)
    attempts = play(agent(cfg), ball_on_shelf(), seed=1)
    assert len(attempts) == 10 and not any(a.success for a in attempts)
    _reference(s, attempts, cfg)
    assert sum(a.tool == "obj3" for a in attempts) >= 5  # it learns the tool that pays


def test_without_a_good_proposal_it_takes_the_best_untried_imagined_action(monkeypatch):
    s = Script(monkeypatch, lambda t, p: p[0] / 600)  # never over T = 2; further right is better
    cfg = SSUPConfig(**SMALL, threshold=2.0)
    attempts = play(agent(cfg), ball_on_shelf(), seed=2)
    _reference(s, attempts, cfg)
    # Counterfactuals at a tried position are imagined actions too: they get tried next.
    assert attempts[1].position == attempts[0].position and attempts[1].tool != attempts[0].tool


def test_a_tried_action_imagined_again_as_a_counterfactual_can_be_tried_again(monkeypatch):
    # Every tool scores the same at a position, further right is better, and nothing clears T:
    # the model works through the tools at the best position, as the published runs do (note 11).
    s = Script(monkeypatch, lambda t, p: p[0] / 600)
    cfg = SSUPConfig(**SMALL, threshold=2.0, retry_counterfactuals=True)
    attempts = play(agent(cfg), ball_on_shelf(), seed=2)
    _reference(s, attempts, cfg)
    actions = [(a.tool, a.position) for a in attempts]
    assert any(a in actions[:i] for i, a in enumerate(actions))  # an action tried before, again
    assert all(a != b for a, b in zip(actions, actions[1:]))  # never the one just tried
    # As S1 is written, a tried action is never tried again.
    s = Script(monkeypatch, lambda t, p: p[0] / 600)
    attempts = play(agent(replace(cfg, retry_counterfactuals=False)), ball_on_shelf(), seed=2)
    _reference(s, attempts, replace(cfg, retry_counterfactuals=False))
    assert len({(a.tool, a.position) for a in attempts}) == len(attempts)


def test_after_each_failure_it_imagines_the_other_tools_there_and_updates_on_all_three(monkeypatch):
    s = Script(monkeypatch, lambda t, p: 0.3 + 0.5 * (t == "obj2"))
    cfg = SSUPConfig(**SMALL, threshold=0.6)
    attempts = play(agent(cfg), ball_on_shelf(), seed=3)
    _reference(s, attempts, cfg)
    assert s.updates[0][0] == s.calls[0][:: cfg.n_sims]  # first: the initial points
    k = 1
    for att, (acts, rewards) in zip(attempts[:-1], s.updates[1:]):
        thoughts = s.calls[k][:: cfg.n_sims][: len(acts) - 3]
        others = s.calls[k + 1][:: cfg.n_sims]
        k += 2
        a = (att.tool, att.position)
        assert acts == thoughts + [a] + others
        assert rewards == pytest.approx([s.score(*x) for x in thoughts] + [att.reward] + [s.score(*x) for x in others])
        assert att.reward == s.real_reward(a)


def test_a_success_ends_the_run(monkeypatch):
    s = Script(monkeypatch, lambda t, p: 0.9 if t == "obj3" else 0.1, solves=lambda t, p: t == "obj3")
    attempts = play(agent(SSUPConfig(**SMALL, threshold=0.5)), ball_on_shelf(), seed=4)
    assert attempts[-1].success and attempts[-1].tool == "obj3"
    assert not any(a.success for a in attempts[:-1])
    # Nothing is imagined after the success: the last batch is the proposals it acted on.
    assert s.calls[-1][:: SMALL["n_sims"]].count((attempts[-1].tool, attempts[-1].position)) == 1


def test_prior_and_simulator_acts_on_a_good_proposal_else_on_a_random_prior_draw(monkeypatch):
    s = Script(monkeypatch, lambda t, p: 0.9 if t == "obj3" else 0.1)  # only obj3 beats T
    cfg = variant("prior_sim", SSUPConfig(**SMALL, threshold=0.5))
    attempts = play(agent(cfg), ball_on_shelf(), seed=5)
    n = cfg.n_sims
    assert s.updates == []
    # No initial points (no policy to start) and no counterfactuals: one batch per placement.
    assert len(s.calls) == len(attempts) == 10
    used, kinds = 0, set()
    for att, batch in zip(attempts, s.calls):
        proposals = batch[::n]
        assert len(proposals) == cfg.n_iters
        good = [i for i, a in enumerate(proposals) if s.score(*a) > cfg.threshold]
        if good:  # the first proposal over T is tried
            assert (att.tool, att.position) == proposals[good[0]]
            used += (good[0] + 1) * n
            kinds.add("proposal")
        else:  # n_iters proposals without one: a fresh prior draw, never imagined (note 8)
            assert all((att.tool, att.position) != a for b in s.calls for a in b)
            used += cfg.n_iters * n
            kinds.add("random")
        assert att.simulations == used
    assert kinds == {"proposal", "random"}


def test_prior_and_updating_simulates_only_its_initial_points_and_tries_the_best_first(monkeypatch):
    s = Script(monkeypatch, lambda t, p: p[0] / 600)
    cfg = variant("prior_update", SSUPConfig(**SMALL))
    attempts = play(agent(cfg), ball_on_shelf(), seed=6)
    assert len(s.calls) == 1 and len(attempts) == 10
    assert {a.simulations for a in attempts} == {3 * SMALL["n_init"] * SMALL["n_sims"]}
    init = s.calls[0][:: SMALL["n_sims"]]
    assert (attempts[0].tool, attempts[0].position) == max(init, key=lambda a: s.score(*a))
    assert [u[0] for u in s.updates[1:]] == [[(a.tool, a.position)] for a in attempts[:-1]]
    # Later placements are the policy's proposals, not the other initial points.
    assert not {(a.tool, a.position) for a in attempts[1:]} & set(init)


def test_simulator_and_updating_proposes_from_the_uniform_prior(monkeypatch):
    s = Script(monkeypatch, lambda t, p: 0.1)
    cfg = variant("sim_update", SSUPConfig(**SMALL))
    play(agent(cfg), ball_on_shelf(), seed=7)
    init = np.array([p for _, p in s.calls[0]])
    # The object prior keeps x near the ball (285..315, tails of 20 px); the uniform one does not.
    assert np.ptp(init[:, 0]) > 150 or np.any(np.abs(init[:, 0] - 300) > 100)


def test_the_same_seed_gives_the_same_run_on_the_real_engine():
    cfg = SSUPConfig(n_init=1, n_sims=2, n_iters=3, threshold=0.95)
    a = play(SSUP(cfg), ball_on_shelf(), seed=11, max_attempts=3)
    assert a == play(SSUP(cfg), ball_on_shelf(), seed=11, max_attempts=3)
    assert a != play(SSUP(cfg), ball_on_shelf(), seed=12, max_attempts=3)
    # Simulating a step's proposals one by one or all at once gives the same run.
    assert a == play(agent(cfg), ball_on_shelf(), seed=11, max_attempts=3)


def test_bad_parameters_are_refused_by_name():
    with pytest.raises(ValueError, match="n_sims"):
        SSUPConfig(n_sims=0)
    with pytest.raises(ValueError, match="unknown SSUP parameter"):
        SSUPConfig.from_dict({"nsims": 4})
    with pytest.raises(ValueError, match="unknown SSUP variant"):
        variant("full")
