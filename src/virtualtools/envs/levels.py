"""Which level an environment plays: a bundled suite level by name, a level file, a Level, or
an instance of a generator template drawn from a seed."""

from __future__ import annotations

import difflib
import hashlib
import json
import os
from functools import lru_cache
from pathlib import Path
from typing import Any

from ..errors import VirtualToolsError
from ..world.level import Level, load_level

SUITE_DIR = Path(__file__).resolve().parents[1] / "levels" / "suite"
MAX_GENERATION_TRIES = 8  # instance seeds tried before a template reset gives up


class UnknownLevel(VirtualToolsError, ValueError):
    """A level name that is neither a bundled level nor an existing level file."""


def suite_names() -> list[str]:
    """The bundled levels' names (their file stems), sorted."""
    return sorted(p.stem for p in SUITE_DIR.glob("*.json"))


@lru_cache(maxsize=128)
def _load(path: str, mtime_ns: int) -> Level:
    return load_level(path)


def load(path: str | Path) -> Level:
    """A level file, cached by path and modification time (environments share their Level)."""
    p = Path(path)
    try:
        stamp = p.stat().st_mtime_ns
    except OSError:
        return load_level(p)  # raises the LevelError that names the file
    return _load(str(p), stamp)


def resolve(level: Any = None, level_path: str | Path | None = None) -> Level:
    """The Level named by ``level`` (a Level, a bundled level's name, or a path) or ``level_path``."""
    if level is not None and level_path is not None:
        raise UnknownLevel("give either level or level_path, not both")
    if level_path is not None:
        return load(level_path)
    if isinstance(level, Level):
        return level
    if isinstance(level, str | Path):
        name = str(level)
        if (SUITE_DIR / f"{name}.json").is_file() and "/" not in name:
            return load(SUITE_DIR / f"{name}.json")
        if Path(name).suffix == ".json" or Path(name).is_file():
            return load(name)
        close = difflib.get_close_matches(name, suite_names(), n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise UnknownLevel(f"no bundled level or level file {name!r}{hint} Bundled: {', '.join(suite_names())}")
    raise UnknownLevel(f"level is a Level, a bundled level's name or a path, got {level!r}")


@lru_cache(maxsize=64)
def generated(template: str, seed: int) -> Level:
    """The instance of ``template`` for ``seed``: deterministic, and costly (the paper's filter
    simulates 100+ placements per draw, 0.3 s to 10 s), so kept in memory and on disk under
    ``cache_dir()/generated``, keyed by the template's version and the engine."""
    from ..levels import generators  # the generators import the level builders: only when used
    from ..world.versions import engine_version
    from .cachedir import cache_dir

    tpl = generators.get(template)
    engine = hashlib.sha256(engine_version().encode()).hexdigest()[:12]
    path = cache_dir() / "generated" / f"{tpl.name}-v{tpl.version}-s{seed}-{engine}.json"
    name = f"{tpl.name}_{seed}"
    try:
        return Level.from_dict(json.loads(path.read_text()), source=str(path), name=name)
    except (OSError, ValueError):  # absent or unreadable (LevelError is a ValueError): generate
        pass
    level = tpl.generate(seed)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(level.to_json())
        os.replace(tmp, path)  # readers never see half a file
    except OSError:
        pass  # a read-only cache only costs time
    return level


def template_names() -> list[str]:
    """The generator templates, in the registry's order."""
    from ..levels import generators

    return list(generators.registry())


def check_template(template: str) -> str:
    """``template`` if it names a generator template (raises the registry's UnknownTemplate)."""
    from ..levels import generators

    return generators.get(template).name
