"""The priors of S2.1: samples lie where the paper's generative procedure puts them."""

from __future__ import annotations

import numpy as np
import pytest
import scenes
from scenes import ball_on_shelf, static_only

from handmade import make_level
from virtualtools import check_many
from virtualtools.agents import AgentError, ObjectPrior, UniformPrior


def _bin_probs(density, edges, fine=50):
    """Probability of each bin under a 1-d density, by the midpoint rule on a fine grid."""
    out = []
    for a, b in zip(edges[:-1], edges[1:]):
        x = np.linspace(a, b, fine + 1)
        mid = (x[:-1] + x[1:]) / 2
        out.append(float(np.sum(density(mid)) * (b - a) / fine))
    return np.array(out)


def _assert_histogram(samples, density, edges):
    """Every bin's count within 4.5 binomial sd of what the density predicts."""
    n = len(samples)
    p = _bin_probs(density, edges)
    counts, _ = np.histogram(samples, edges)
    sd = np.sqrt(n * p * (1 - p)) + 1.0
    assert np.all(np.abs(counts - n * p) < 4.5 * sd), np.c_[edges[:-1], counts, n * p].round(1)


def test_the_x_density_is_uniform_over_the_box_with_gaussian_tails():
    prior = ObjectPrior(ball_on_shelf(), sigma_x=20, sigma_y=100)
    left, right = prior.boxes[0, :2]
    assert (left, right) == (285, 315)  # the ball: centre 300, radius 15

    # v ~ U(left - sx, right + sx); outside the box, x ~ N(edge, sx): the uniform part plus sx
    # times each edge's normal, over the widened width (70 px).
    def phi(z):
        return np.exp(-z * z / 2) / np.sqrt(2 * np.pi)

    d = prior.density_x(np.array([290.0, 310.0, 265.0]), 0)
    assert d[0] == pytest.approx((1 + phi(5 / 20) + phi(25 / 20)) / 70)
    assert d[1] == pytest.approx(d[0])  # symmetric about the centre
    assert d[2] == pytest.approx((phi(1) + phi(50 / 20)) / 70)
    xs = np.linspace(0, 600, 60001)
    assert np.sum(prior.density_x(xs, 0)) * 0.01 == pytest.approx(1, abs=1e-3)
    raw = prior._raw(40000, np.random.default_rng(1))
    _assert_histogram(raw[:, 0], lambda x: prior.density_x(x, 0), np.linspace(200, 400, 41))


def test_the_y_density_is_a_normal_around_the_object_truncated_to_the_world():
    prior = ObjectPrior(ball_on_shelf(), sigma_x=20, sigma_y=250)
    raw = prior._raw(40000, np.random.default_rng(2))
    assert raw[:, 1].min() >= 0 and raw[:, 1].max() <= 600
    ys = np.linspace(0, 600, 60001)
    assert np.sum(prior.density_y(ys, 0)) * 0.01 == pytest.approx(1, abs=1e-3)
    _assert_histogram(raw[:, 1], lambda y: prior.density_y(y, 0), np.linspace(0, 600, 31))


def test_the_object_is_chosen_uniformly():
    level = make_level(
        {
            "A": {"type": "Ball", "color": "red", "density": 1, "radius": 10, "position": [100, 300]},
            "B": {
                "type": "Poly",
                "color": "blue",
                "density": 1,
                "vertices": [[400, 100], [400, 140], [520, 140], [520, 100]],
            },
        },
        None,
    )
    prior = ObjectPrior(level, sigma_x=10, sigma_y=80)
    raw = prior._raw(40000, np.random.default_rng(3))

    def mixture(x):
        return (prior.density_x(x, 0) + prior.density_x(x, 1)) / 2

    _assert_histogram(raw[:, 0], mixture, np.linspace(0, 600, 61))


def test_samples_are_legal_seeded_and_in_draw_order():
    level = ball_on_shelf()
    prior = ObjectPrior(level, sigma_x=20, sigma_y=100)
    pts = prior.sample("obj1", 300, np.random.default_rng(4))
    assert pts.shape == (300, 2)
    assert all(c.legal for c in check_many(level, [("obj1", tuple(p)) for p in pts]))
    assert np.array_equal(pts, prior.sample("obj1", 300, np.random.default_rng(4)))
    # Each sample is a raw draw, in order: legal draws as drawn (y clipped), an illegal one moved
    # down at its own x, a draw with nothing legal below dropped.
    raw = prior._raw(64, np.random.default_rng(5))
    lo, hi = prior._y_range("obj1")
    clipped = raw.copy()
    clipped[:, 1] = np.clip(raw[:, 1], lo, hi)
    legal = np.array([c.legal for c in check_many(level, [("obj1", tuple(p)) for p in clipped])])
    got = prior.sample("obj1", 10, np.random.default_rng(5))
    xs = list(raw[:, 0])
    where = [xs.index(x) for x in got[:, 0]]
    assert where == sorted(where)
    for (_x, y), i in zip(got, where):
        if legal[i]:
            assert y == clipped[i, 1]
        else:
            assert y < clipped[i, 1]


def test_y_is_clipped_to_the_world_and_moved_under_what_it_overlaps():
    """S2.1's truncation as the published runs show it (masses at y = 48 and 62 on Bridge)."""
    level = ball_on_shelf()  # shelf from y 250 to 270 over x 250..350, ball on it
    prior = ObjectPrior(level, sigma_x=20, sigma_y=100)
    ext = np.concatenate([np.asarray(p) for p in level.tools["obj1"]])[:, 1]
    lo, hi = prior._y_range("obj1")
    assert (lo, hi) == (3 - ext.min(), 600 - 3 - ext.max())
    # A draw below the floor rests GAP px above it, one above the top GAP px below it; one in
    # the (dynamic) ball goes GAP px under the highest legal y below it (under the shelf); one in
    # the static shelf is drawn again.
    draws = np.array([[100.0, -50.0], [300.0, 290.0], [100.0, 1000.0], [300.0, 262.0]])
    pts, legal = prior._legalise("obj1", draws)
    assert list(legal) == [True, True, True, False]
    assert pts[0, 1] == lo and pts[2, 1] == hi
    y = pts[1, 1]
    assert y < 250 + ext.min()  # under the shelf
    # GAP px below the highest legal y (the bisection finds that boundary within 0.2 px).
    under = [c.legal for c in check_many(level, [("obj1", (300.0, y + 3 - 0.01)), ("obj1", (300.0, y + 3.2))])]
    assert under == [True, False]
    # In the ball on a wall that reaches the floor, nothing legal lies below: the draw is dropped.
    walled = make_level(
        {
            "Wall": {
                "type": "Poly",
                "color": "black",
                "density": 0,
                "vertices": [[0, 0], [0, 300], [200, 300], [200, 0]],
            },
            "Ball": {"type": "Ball", "color": "red", "density": 1, "radius": 15, "position": [100, 315]},
        },
        None,
    )
    _, legal = ObjectPrior(walled, 20, 100)._legalise("obj1", np.array([[100.0, 315.0], [100.0, 450.0]]))
    assert list(legal) == [False, True]
    # A draw in a no-placement region is drawn again, not moved under it.
    blocked = make_level(
        {"Ball": {"type": "Ball", "color": "red", "density": 1, "radius": 15, "position": [100, 115]}},
        None,
        blocks={"No": {"color": "grey", "vertices": [[200, 300], [200, 600], [400, 600], [400, 300]]}},
    )
    _, legal = ObjectPrior(blocked, 20, 100)._legalise("obj1", np.array([[300.0, 400.0], [300.0, 200.0]]))
    assert list(legal) == [False, True]


def test_a_level_keeps_its_columns_while_a_sweep_plays_many_other_levels(monkeypatch):
    """The runner plays run i of every level before run i + 1: a level's legal columns must still
    be cached when its next run comes, however many levels the sweep has (the cache used to
    hold 16 levels, so a sweep of more levels could empty it of a level before its next run)."""
    import virtualtools.agents.prior as prior_module

    checked = []
    real = prior_module.check_positions

    def counting(level, tool, xy, **kw):
        checked.append(len(xy))
        return real(level, tool, xy, **kw)

    monkeypatch.setattr(prior_module, "check_positions", counting)
    monkeypatch.setattr(prior_module, "_COLUMNS", type(prior_module._COLUMNS)())
    # A draw inside the ball is moved under it: at x = 300 that needs the tool's column there.
    draw = np.array([[300.0, 290.0]])
    levels = [ball_on_shelf()] + [
        make_level({"Shelf": {**scenes.SHELF}, "Ball": {**scenes.BALL, "position": [300, 285 + k]}}, None)
        for k in range(1, 25)
    ]
    assert len({lv.content_hash() for lv in levels}) == 25
    for lv in levels:
        for tool in lv.tool_order:
            ObjectPrior(lv, 20, 100)._legalise(tool, draw)
    column = len(np.arange(0.0, 601.0, prior_module.COLUMN_STEP))
    assert checked.count(column) == 25 * 3  # one column per level and tool
    checked.clear()
    again, legal = ObjectPrior(levels[0], 20, 100)._legalise(levels[0].tool_order[0], draw)
    assert legal[0] and again[0, 1] < 250 and column not in checked  # the first level's column was kept
    assert max(checked) == 1  # only the draw and its bisection were checked


def test_the_uniform_prior_covers_the_world():
    level = ball_on_shelf()
    prior = UniformPrior(level)
    raw = prior._raw(40000, np.random.default_rng(6))
    _assert_histogram(raw[:, 0], lambda x: np.full_like(x, 1 / 600), np.linspace(0, 600, 31))
    assert prior.density(np.array([10.0]), np.array([10.0]))[0] == 1 / 600**2
    acts = prior.sample_actions(90, np.random.default_rng(7))
    assert {t for t, _ in acts} == {"obj1", "obj2", "obj3"}
    assert all(c.legal for c in check_many(level, acts))


def test_a_level_without_dynamic_objects_is_refused_by_name():
    with pytest.raises(AgentError, match="no dynamic object"):
        ObjectPrior(static_only(), 20, 100)
