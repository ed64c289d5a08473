"""Fixtures for the whole suite."""

from __future__ import annotations

import os
from pathlib import Path

import pytest


@pytest.fixture(scope="session", autouse=True)
def private_cache(tmp_path_factory: pytest.TempPathFactory):
    """Everything the package caches (generated levels, guessing rates, action caches, ranking
    tables) goes to a temporary folder for the session, never the user's cache; commands the
    tests start inherit it through the environment."""
    old = os.environ.get("VIRTUALTOOLS_CACHE_DIR")
    os.environ["VIRTUALTOOLS_CACHE_DIR"] = str(tmp_path_factory.mktemp("vtcache"))
    yield Path(os.environ["VIRTUALTOOLS_CACHE_DIR"])
    if old is None:
        del os.environ["VIRTUALTOOLS_CACHE_DIR"]
    else:
        os.environ["VIRTUALTOOLS_CACHE_DIR"] = old
