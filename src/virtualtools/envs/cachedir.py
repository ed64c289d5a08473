"""Where the environments keep what they cache (action caches, generated levels): a module of
its own so that envs/levels.py and envs/cache.py both use it without importing each other."""

from __future__ import annotations

import os
from pathlib import Path


def cache_dir(path: str | Path | None = None) -> Path:
    """Where action caches live: ``path``, ``$VIRTUALTOOLS_CACHE_DIR``, or the user's cache dir."""
    if path is not None:
        return Path(path)
    env = os.environ.get("VIRTUALTOOLS_CACHE_DIR")
    if env:
        return Path(env)
    try:
        import platformdirs

        return Path(platformdirs.user_cache_dir("virtualtools"))
    except ImportError:
        base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
        return Path(base) / "virtualtools"
