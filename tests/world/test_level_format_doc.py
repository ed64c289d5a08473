"""docs/level-format.md: its example level loads and is solvable, and its Python runs as shown."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import virtualtools as vt

DOCS = Path(__file__).resolve().parents[2] / "docs"


def test_the_example_level_loads_round_trips_and_has_a_solution():
    path = DOCS / "examples" / "drop.json"
    level = vt.load_level(path)
    assert level.to_json() == path.read_text()
    assert not vt.simulate_no_action(level).success
    assert vt.simulate(level, "obj1", (250, 400)).success
    assert not vt.is_legal(level, "obj1", (500, 400))  # inside the grey block


def test_the_python_on_the_page_runs(tmp_path, monkeypatch):
    text = (DOCS / "level-format.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert blocks
    monkeypatch.chdir(tmp_path)
    (tmp_path / "docs").symlink_to(DOCS)
    for code in blocks:
        exec(compile(code, "level-format.md", "exec"), {})
    assert vt.load_level(tmp_path / "heavier.json").objects["Ball"].density == 2


@pytest.mark.parametrize("name", ["PLACED"])
def test_the_reserved_name_is_refused(name):
    level = vt.load_level(DOCS / "examples" / "drop.json")
    with pytest.raises(vt.LevelError, match="PLACED"):
        level.with_object(name, level.objects["Shelf"])
