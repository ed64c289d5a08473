"""Fixtures for the environment tests: a private cache directory, the suite's certified solutions."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

SUITE = Path(__file__).resolve().parents[2] / "src" / "virtualtools" / "levels" / "suite"


@pytest.fixture(scope="session", autouse=True)
def private_cache(tmp_path_factory: pytest.TempPathFactory):
    """Generated levels and action caches go to a temporary folder, never the user's cache."""
    old = os.environ.get("VIRTUALTOOLS_CACHE_DIR")
    os.environ["VIRTUALTOOLS_CACHE_DIR"] = str(tmp_path_factory.mktemp("vtcache"))
    yield Path(os.environ["VIRTUALTOOLS_CACHE_DIR"])
    if old is None:
        del os.environ["VIRTUALTOOLS_CACHE_DIR"]
    else:
        os.environ["VIRTUALTOOLS_CACHE_DIR"] = old


@pytest.fixture(scope="session")
def solutions() -> dict[str, list[dict]]:
    """Each bundled level's certified solutions (``meta.solutions``: tool name and position)."""
    return {p.stem: json.loads(p.read_text())["meta"]["solutions"] for p in sorted(SUITE.glob("*.json"))}


@pytest.fixture(scope="session")
def failures() -> dict[str, list[dict]]:
    """Each bundled level's recorded failing legal placements (``meta.failures``)."""
    return {p.stem: json.loads(p.read_text())["meta"].get("failures", []) for p in sorted(SUITE.glob("*.json"))}
