"""A precomputed, seeded action cache per level, for baselines that rank actions (as PHYRE's do).

``action_cache(level, per_tool=N, seed=s)`` samples N legal placements per tool, uniformly over
the world (a seeded stream per tool), simulates them with deterministic physics, and stores
tool, position, success, minimum distance and the paper's reward as ``.npz``. The file is keyed
by the level's content hash, the engine (:func:`virtualtools.engine_version`), N and the seed,
so a changed level or engine never reads a stale cache. Where: ``cache_dir`` argument, else
``$VIRTUALTOOLS_CACHE_DIR``, else the user's cache directory (``platformdirs`` when installed,
``~/.cache/virtualtools`` otherwise), under ``actions/``.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import VirtualToolsError
from ..world.level import Level
from ..world.reward import baseline_distance
from ..world.simulate import check_many, simulate_many
from . import levels
from .cachedir import cache_dir

FORMAT = 1
MAX_ROUNDS = 50  # candidate rounds per tool before a tool with few legal points stops


class CacheError(VirtualToolsError, ValueError):
    """An action cache argument or file is wrong."""


_resolve_dir = cache_dir  # action_cache's argument of the same name shadows it


@dataclass(frozen=True)
class ActionCache:
    """Simulated placements of one level: row k is tool ``tools[tool[k]]`` at ``position[k]``."""

    level_name: str
    level_hash: str
    engine: str
    seed: int
    per_tool: int
    tools: tuple[str, ...]
    tool: np.ndarray  # (n,) int64, index into tools
    position: np.ndarray  # (n, 2) float64, world coordinates
    success: np.ndarray  # (n,) bool
    min_distance: np.ndarray  # (n,) float64 (inf where nothing measures it)
    reward: np.ndarray  # (n,) float64, the paper's normalised reward
    path: Path | None = None

    def __len__(self) -> int:
        return len(self.tool)

    def actions(self, index: Any = None) -> list[tuple[str, tuple[float, float]]]:
        """The placements (all, or those at ``index``) as ``(tool name, (x, y))``."""
        idx = np.arange(len(self)) if index is None else np.atleast_1d(index)
        return [(self.tools[int(self.tool[k])], (float(self.position[k, 0]), float(self.position[k, 1]))) for k in idx]

    def ranked(self) -> np.ndarray:
        """Row indices, best first: by reward (1 for a success), ties in row order."""
        return np.argsort(-self.reward, kind="stable")

    def success_rate(self, tool: str | None = None) -> float:
        """The share of successes (of one tool's rows, or of all)."""
        rows = self.success if tool is None else self.success[self.tool == self.tools.index(tool)]
        return float(rows.mean()) if len(rows) else 0.0


def _sample(level: Level, per_tool: int, seed: int) -> tuple[list[int], list[tuple[float, float]]]:
    W, H = level.world.dims
    tools, points = [], []
    for ti, name in enumerate(level.tool_order):
        rng = np.random.default_rng([seed, ti])
        found: list[tuple[float, float]] = []
        for _ in range(MAX_ROUNDS):
            pts = np.round(np.column_stack([rng.uniform(0, W, 4 * per_tool), rng.uniform(0, H, 4 * per_tool)]), 2)
            cand = [(float(x), float(y)) for x, y in pts]
            legal = check_many(level, [(name, p) for p in cand])
            found += [p for p, ok in zip(cand, legal) if ok.legal]
            if len(found) >= per_tool:
                break
        found = found[:per_tool]
        tools += [ti] * len(found)
        points += found
    return tools, points


def _file(level: Level, engine: str, per_tool: int, seed: int, where: Path) -> Path:
    name = re.sub(r"[^A-Za-z0-9_.-]", "_", level.name or "level")
    eng = hashlib.sha256(engine.encode()).hexdigest()[:12]
    return where / "actions" / f"{name}-{level.content_hash()[:16]}-{eng}-n{per_tool}-s{seed}.npz"


def action_cache(
    level: Any,
    *,
    per_tool: int = 1000,
    seed: int = 0,
    cache_dir: str | Path | None = None,
    executor: Any = None,
    refresh: bool = False,
) -> ActionCache:
    """The action cache of ``level`` (a Level, a bundled level's name or a path): read from the
    cache directory, or computed (``per_tool`` x 3 simulations; ``executor`` as
    :func:`virtualtools.simulate_many`) and written there. ``refresh`` recomputes it."""
    from ..world.versions import engine_version

    if isinstance(per_tool, bool) or not isinstance(per_tool, int) or per_tool < 1:
        raise CacheError(f"per_tool must be a positive integer, got {per_tool!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise CacheError(f"seed must be a non-negative integer, got {seed!r}")
    lv = levels.resolve(level)
    engine = engine_version()
    path = _file(lv, engine, per_tool, seed, _resolve_dir(cache_dir))
    if path.exists() and not refresh:
        cached = _read(path)
        if cached.engine == engine and cached.level_hash == lv.content_hash():
            return cached
    tools, points = _sample(lv, per_tool, seed)
    outs = simulate_many(lv, list(zip((lv.tool_order[t] for t in tools), points)), executor=executor)
    d0 = baseline_distance(lv)
    dist = np.array([o.min_distance for o in outs], dtype=np.float64)
    success = np.array([o.success for o in outs], dtype=bool)
    finite = np.isfinite(d0) and d0 > 0
    rew = np.where(success, 1.0, 1.0 - dist / d0 if finite else 0.0)
    cache = ActionCache(
        level_name=lv.name or "",
        level_hash=lv.content_hash(),
        engine=engine,
        seed=seed,
        per_tool=per_tool,
        tools=tuple(lv.tool_order),
        tool=np.array(tools, dtype=np.int64),
        position=np.array(points, dtype=np.float64).reshape(-1, 2),
        success=success,
        min_distance=dist,
        reward=rew.astype(np.float64),
        path=path,
    )
    _write(cache, path)
    return cache


def _write(cache: ActionCache, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    meta = {
        "format": FORMAT,
        "level_name": cache.level_name,
        "level_hash": cache.level_hash,
        "engine": cache.engine,
        "seed": cache.seed,
        "per_tool": cache.per_tool,
        "tools": list(cache.tools),
    }
    # Written next to its final name and renamed: a reader never sees half a file.
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".npz.tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            np.savez(
                f,
                meta=np.array(json.dumps(meta)),
                tool=cache.tool,
                position=cache.position,
                success=cache.success,
                min_distance=cache.min_distance,
                reward=cache.reward,
            )
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _read(path: Path) -> ActionCache:
    try:
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z["meta"]))
            arrays = {k: z[k] for k in ("tool", "position", "success", "min_distance", "reward")}
    except (OSError, ValueError, KeyError) as e:
        raise CacheError(f"{path}: not a readable action cache ({e})") from None
    if meta.get("format") != FORMAT:
        raise CacheError(f"{path}: action cache format {meta.get('format')!r}, expected {FORMAT}")
    return ActionCache(
        level_name=meta["level_name"],
        level_hash=meta["level_hash"],
        engine=meta["engine"],
        seed=int(meta["seed"]),
        per_tool=int(meta["per_tool"]),
        tools=tuple(meta["tools"]),
        path=path,
        **arrays,
    )
