"""Every design in levels/ builds, and a design that ships rebuilds its bundled file's physics."""

from __future__ import annotations

import json

import pytest

from virtualtools.levels import SUITE_DIR
from virtualtools.levels.concept_designs import CONCEPT_DESIGNS
from virtualtools.levels.write_suite import ALL_DESIGNS

NAMES = [d.name for d in ALL_DESIGNS]


def test_design_names_are_unique_and_every_bundled_file_has_one():
    assert len(set(NAMES)) == len(NAMES)
    bundled = {p.stem for p in SUITE_DIR.glob("*.json")}
    assert bundled <= set(NAMES), f"bundled levels without a design: {bundled - set(NAMES)}"


@pytest.mark.parametrize("design", ALL_DESIGNS, ids=NAMES)
def test_design_builds(design):
    level = design.level()
    assert level.name == design.name
    assert set(level.tool_order) == {"obj1", "obj2", "obj3"}
    assert level.gcond is not None and level.objects
    bundled = SUITE_DIR / f"{design.name}.json"
    if bundled.exists():
        d, ref = level.to_dict(), json.loads(bundled.read_text())
        assert d["world"] == ref["world"] and d["tools"] == ref["tools"]


def test_flinger_uses_the_catapult_templates_current_parameters():
    from virtualtools.levels.generators import catapult

    (flinger,) = [d for d in CONCEPT_DESIGNS if d.name == "Flinger"]
    assert set(flinger.params) == set(catapult.RANGES)
