"""Experiment configs: the paper's design by default, and errors that name the field."""

from __future__ import annotations

import json
import random

import pytest

from virtualtools.errors import VirtualToolsError
from virtualtools.web.experiment import SUITE, ExperimentError, load_experiment


def test_the_default_design_is_the_papers():
    exp = load_experiment()
    pairs = {n: exp.levels[n].pair for n in exp.main if exp.levels[n].pair}
    unpaired = [n for n in exp.main if not exp.levels[n].pair]
    orders = []
    for seed in range(5):
        plan = exp.plan(random.Random(seed))
        assert [s["stage"] for s in plan[:5]] == ["consent", "instructions", "playground", "practice", "practice"]
        assert plan[-1]["stage"] == "debrief"
        main = [s["level"] for s in plan if s["stage"] == "main"]
        assert set(unpaired) <= set(main)
        for a, b in pairs.items():
            assert (a in main) != (b in main)
        assert len(main) == len(unpaired) + len(pairs) // 2
        orders.append(main)
    assert len({tuple(o) for o in orders}) == 5  # the order is randomised
    assert exp.plan(random.Random(1)) == exp.plan(random.Random(1))


@pytest.mark.parametrize(
    "cfg, words",
    [
        ({"levls": []}, ["levls", "unknown field"]),
        ({"playground": {"min_secs": 3}}, ["playground.min_secs"]),
        ({"design": "latin"}, ["design", "latin"]),
        ({"time_limit_s": -1}, ["time_limit_s"]),
        ({"levels": ["nowhere/"]}, ["levels[0]", "nowhere"]),
        ({"resume": "maybe"}, ["resume"]),
        ({"playground": {"min_seconds": "30"}}, ["playground.min_seconds"]),
        ({"practice": 3}, ["practice", "mapping"]),
        ({"codes": {"completion": 123}}, ["codes.completion"]),
    ],
)
def test_config_errors_name_the_field(tmp_path, cfg, words):
    p = tmp_path / "c.json"
    p.write_text(json.dumps(cfg))
    with pytest.raises(ExperimentError) as e:
        load_experiment(p)
    assert isinstance(e.value, VirtualToolsError)
    for w in words:
        assert w in str(e.value)
    assert str(p) in str(e.value)


def test_yaml_configs_and_bad_files(tmp_path):
    pytest.importorskip("yaml")
    p = tmp_path / "c.yaml"
    p.write_text(f"name: y\nlevels: ['{SUITE / 'CupCart.json'}']\ndesign: fixed\n")
    assert load_experiment(p).main == ["CupCart"]
    p.write_text("name: [unclosed\n")
    with pytest.raises(ExperimentError, match="not valid YAML"):
        load_experiment(p)
    with pytest.raises(ExperimentError, match="cannot read"):
        load_experiment(tmp_path / "missing.json")


def test_the_papers_design_on_the_published_files_pairs_the_levels_by_name(tool_games, tmp_path):
    # The release's files carry no meta.pair: the A/B pairs come from their names, so each
    # participant sees the 8 unpaired levels and one level of each of the 6 pairs (14, S1.1).
    import random

    levels = tool_games / "levels"
    cfg = {
        "levels": [
            str(levels / "Original"),
            str(levels / "Fork" / "Towers_A.json"),
            str(levels / "Fork" / "Towers_B.json"),
        ]
    }
    (tmp_path / "paper.json").write_text(json.dumps(cfg))
    exp = load_experiment(tmp_path / "paper.json")
    assert "8 unpaired levels and one level of each of 6 A/B pairs" in exp.design_summary()
    for seed in range(20):
        main = [s["level"] for s in exp.plan(random.Random(seed)) if s["stage"] == "main"]
        assert len(main) == 14
        for base in ("Falling", "Launch", "Prevention", "Shafts", "Table", "Towers"):
            assert sum(m.startswith(base + "_") for m in main) == 1, (seed, main)
    assert exp.levels["Launch_A"].variant == "A" and exp.levels["Launch_B"].pair == "Launch_A"
