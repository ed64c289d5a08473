"""Fixtures for the world tests: the shared level files, read through ../shared (never copied)."""

from __future__ import annotations

from pathlib import Path

import pytest

TOOL_GAMES = Path(__file__).resolve().parents[2] / ".." / "shared" / "tool-games"


@pytest.fixture(scope="session")
def tool_games() -> Path:
    if not TOOL_GAMES.is_dir():
        pytest.skip("needs the published tool-games data at ../shared/tool-games (absent here)")
    return TOOL_GAMES.resolve()


@pytest.fixture(scope="session")
def shared_levels(tool_games: Path) -> list[Path]:
    return sorted((tool_games / "levels").glob("*/*.json"))
