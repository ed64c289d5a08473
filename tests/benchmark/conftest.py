"""Fixtures for the benchmark tests: the shared data's paths (the private cache is tests/conftest.py's)."""

from __future__ import annotations

from pathlib import Path

import pytest

SHARED = Path(__file__).resolve().parents[3] / "shared" / "tool-games"
LEVELS = SHARED / "levels"
HUMANS = SHARED / "data" / "original_levels" / "humans" / "FullGameSuccessData.csv"


@pytest.fixture(scope="session")
def shared_levels() -> Path:
    if not LEVELS.is_dir():
        pytest.skip(f"the published levels are not at {LEVELS} (../shared/tool-games relative to the repository)")
    return LEVELS


@pytest.fixture(scope="session")
def humans() -> Path:
    if not HUMANS.is_file():
        pytest.skip(f"people's data are not at {HUMANS} (../shared/tool-games relative to the repository)")
    return HUMANS
