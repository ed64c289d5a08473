"""docs/experiments.md's example config is a valid config."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

DOC = Path(__file__).resolve().parents[2] / "docs" / "experiments.md"


def test_the_example_config_loads(tmp_path):
    yaml = pytest.importorskip("yaml")
    from virtualtools.web.experiment import SUITE, load_experiment

    block = re.search(r"```yaml\n(.*?)```", DOC.read_text(), re.S).group(1)
    cfg = yaml.safe_load(block)
    assert cfg["design"] == "paper"
    (tmp_path / "levels").symlink_to(SUITE)
    (tmp_path / "my-study.yaml").write_text(block)
    exp = load_experiment(tmp_path / "my-study.yaml")
    assert exp.name == "my-study" and len(exp.main) == len(list(SUITE.glob("*.json")))
    assert exp.config["practice"]["time_limit_s"] == 180
