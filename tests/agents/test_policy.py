"""The mixture policy of S2.3 and its policy-gradient update (Eq. 2)."""

from __future__ import annotations

import numpy as np
import pytest

from virtualtools.agents import MixturePolicy

TOOLS = ["obj1", "obj2", "obj3"]


def _policy(seed=0):
    pts = {t: np.random.default_rng(seed + i).uniform(200, 400, size=(3, 2)) for i, t in enumerate(TOOLS)}
    return MixturePolicy.from_points(pts)


def test_the_gradient_is_that_of_log_pi():
    pol = _policy()
    pol.w = np.array([0.3, -0.2, 0.1])
    a = ("obj2", (310.0, 280.0))
    gw, gm, gs = pol.grad_log_prob(*a)
    h = 1e-6
    for arr, g in ((pol.w, gw), (pol.mean, gm), (pol.log_sd, gs)):
        for idx in np.ndindex(arr.shape):
            old = arr[idx]
            arr[idx] = old + h
            up = pol.log_prob(*a)
            arr[idx] = old - h
            down = pol.log_prob(*a)
            arr[idx] = old
            assert g[idx] == pytest.approx((up - down) / (2 * h), rel=1e-5, abs=1e-8)


def test_a_rewarded_action_pulls_its_tool_by_alpha_r():
    pol = _policy()
    mean0, p0 = pol.mean.copy(), pol.probs.copy()
    target = np.array([500.0, 100.0])
    pol.update([("obj3", tuple(target))], [1.0], lr=0.5)
    # Fisher-scaled Eq. 2: the mean moves alpha * r of the way; other tools' Gaussians stay.
    assert pol.mean[2] == pytest.approx(mean0[2] + 0.5 * (target - mean0[2]))
    assert np.array_equal(pol.mean[:2], mean0[:2])
    assert pol.probs[2] > p0[2]
    # A negative reward pushes away instead.
    pol2 = _policy()
    pol2.update([("obj3", tuple(target))], [-0.5], lr=0.5)
    assert np.linalg.norm(pol2.mean[2] - target) > np.linalg.norm(mean0[2] - target)


def test_policy_gradient_moves_the_mixture_toward_rewarded_actions():
    # Toy reward: only obj2 near (450, 150) pays; the policy starts elsewhere and wide.
    target = np.array([450.0, 150.0])

    def toy(tool, pos):
        if tool != "obj2":
            return 0.0
        return float(np.exp(-np.sum((np.asarray(pos) - target) ** 2) / (2 * 80.0**2)))

    pol = MixturePolicy(TOOLS, np.zeros(3), np.full((3, 2), 300.0), np.log(np.full((3, 2), 120.0)))
    rng = np.random.default_rng(0)
    before = np.linalg.norm(pol.mean[1] - target)
    for _ in range(150):
        acts = pol.sample(rng, 8)
        pol.update(acts, [toy(*a) for a in acts], lr=0.1)
    assert pol.probs[1] > 0.8
    assert np.linalg.norm(pol.mean[1] - target) < min(25.0, before / 4)
    assert np.all(pol.sd[1] < 120.0)  # and it narrows onto the rewarded place


def test_sampling_is_seeded_and_follows_the_weights():
    pol = _policy()
    pol.w = np.log(np.array([0.2, 0.5, 0.3]))
    a = pol.sample(np.random.default_rng(3), 20000)
    assert a[:50] == pol.sample(np.random.default_rng(3), 20000)[:50]
    share = np.mean([t == "obj2" for t, _ in a])
    assert share == pytest.approx(0.5, abs=0.015)
    xy = np.array([p for t, p in a if t == "obj1"])
    assert xy.mean(axis=0) == pytest.approx(pol.mean[0], abs=4 * pol.sd[0].max() / np.sqrt(len(xy)))
