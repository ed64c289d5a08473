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
