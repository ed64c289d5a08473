from __future__ import annotations

import json
from pathlib import Path

import pytest

from virtualtools.levels import SUITE_DIR
from virtualtools.world import Level

SUITE = SUITE_DIR
FILES = sorted(SUITE.glob("*.json"))


def load(path: Path) -> Level:
    return Level.from_dict(json.loads(path.read_text()), name=path.stem)


@pytest.fixture(scope="session")
def suite() -> dict[str, Level]:
    return {p.stem: load(p) for p in FILES}
