"""Fixtures for the environment tests: the suite's certified solutions (the private cache is tests/conftest.py's)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

SUITE = Path(__file__).resolve().parents[2] / "src" / "virtualtools" / "levels" / "suite"


@pytest.fixture(scope="session")
def solutions() -> dict[str, list[dict]]:
    """Each bundled level's certified solutions (``meta.solutions``: tool name and position)."""
    return {p.stem: json.loads(p.read_text())["meta"]["solutions"] for p in sorted(SUITE.glob("*.json"))}


@pytest.fixture(scope="session")
def failures() -> dict[str, list[dict]]:
    """Each bundled level's recorded failing legal placements (``meta.failures``)."""
    return {p.stem: json.loads(p.read_text())["meta"].get("failures", []) for p in sorted(SUITE.glob("*.json"))}


@pytest.fixture(scope="session")
def shared_levels() -> Path:
    """The published levels folder (../shared/tool-games/levels, beside the repository)."""
    levels = Path(__file__).resolve().parents[3] / "shared" / "tool-games" / "levels"
    if not levels.is_dir():
        pytest.skip(f"the published levels are not at {levels} (../shared/tool-games relative to the repository)")
    return levels
