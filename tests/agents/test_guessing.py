"""The guessing baseline: the grid's exact rates against Monte-Carlo guessing, and its files."""

from __future__ import annotations

import numpy as np
import pytest
from scenes import tool_into_cup

from virtualtools import simulate_many
from virtualtools.agents import UniformPrior
from virtualtools.agents.guessing import attempt_distribution, level_rate, tool_rates, write_guessing_stats
from virtualtools.analysis.loading import read_guessing


def test_the_grid_rate_agrees_with_monte_carlo_guessing():
    level = tool_into_cup()
    rates = tool_rates(level, step=20)
    assert {r.tool for r in rates.values()} == {"obj1", "obj2", "obj3"}
    p = rates["obj1"].rate
    assert 0.2 < p < 0.8  # a level where the comparison means something
    n = 600
    pts = UniformPrior(level).sample("obj1", n, np.random.default_rng(0))
    won = np.mean([o.success for o in simulate_many(level, [("obj1", tuple(q)) for q in pts])])
    half = 3.3 * np.sqrt(p * (1 - p) / n)  # a 99.9% interval around the grid's value
    assert abs(won - p) < half, (won, p, half)


def test_the_attempt_distribution_is_geometric_and_complete():
    d = attempt_distribution(0.25)
    assert len(d) == 11 and d.sum() == pytest.approx(1)
    assert d[0] == 0.25 and d[1] == pytest.approx(0.75 * 0.25) and d[-1] == pytest.approx(0.75**10)
    assert level_rate({"a": 0.1, "b": 0.2, "c": 0.6}) == pytest.approx(0.3)


def test_guessing_stats_is_written_in_the_published_format(tmp_path):
    out = tmp_path / "guessing_stats.csv"
    write_guessing_stats({"Basic": {"obj1": 0.25, "obj2": 0.5, "obj3": 0.0}, "Gap": {"obj1": 0.1}}, out)
    assert out.read_text().splitlines() == ["Basic,obj1,0.25", "Basic,obj2,0.5", "Basic,obj3,0.0", "Gap,obj1,0.1"]
    data = read_guessing(out)
    assert data.outcomes["Basic"].p == pytest.approx(0.25)
