"""Fixtures for the benchmark tests: a private cache directory, the shared data's paths."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

SHARED = Path(__file__).resolve().parents[3] / "shared" / "tool-games"
LEVELS = SHARED / "levels"
HUMANS = SHARED / "data" / "original_levels" / "humans" / "FullGameSuccessData.csv"


@pytest.fixture(scope="session", autouse=True)
def private_cache(tmp_path_factory: pytest.TempPathFactory):
    """Generated levels, guessing rates and ranking tables go to a temporary folder."""
    old = os.environ.get("VIRTUALTOOLS_CACHE_DIR")
    os.environ["VIRTUALTOOLS_CACHE_DIR"] = str(tmp_path_factory.mktemp("vtcache"))
    yield Path(os.environ["VIRTUALTOOLS_CACHE_DIR"])
    if old is None:
        del os.environ["VIRTUALTOOLS_CACHE_DIR"]
    else:
        os.environ["VIRTUALTOOLS_CACHE_DIR"] = old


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
