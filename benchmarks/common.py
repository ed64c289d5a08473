"""Shared pieces of the benchmarks: the placements they time, and reference loops."""

from __future__ import annotations

import csv
import random
import statistics
import time
from pathlib import Path

from virtualtools import load_level
from virtualtools.world.bridge import Engine, bundle_path
from virtualtools.world.files import find_level_files
from virtualtools.world.simulate import core_options, describe

TOOL_GAMES = Path(__file__).resolve().parents[1] / ".." / "shared" / "tool-games"
PAPER_LEVELS = None  # the 20 levels of the paper: every file but FridgeMagnet


def need_data() -> Path:
    if not TOOL_GAMES.is_dir():
        raise SystemExit("benchmarks need the published tool-games data at ../shared/tool-games")
    return TOOL_GAMES


def level_files() -> dict[str, Path]:
    return find_level_files([need_data() / "levels"])


def human_placements(per_level: int | None = None, total: int | None = None, seed: int = 0, paper_only: bool = True):
    """Legal human placements from the reference replay: (level_json, tool, x, y); all the
    distinct ones (sorted) unless ``per_level`` or ``total`` asks for a seeded sample."""
    with open(need_data() / "reference" / "replay_reference.csv") as f:
        rows = [r for r in csv.DictReader(f) if r["eps_legal"] == "True"]
    if paper_only:
        rows = [r for r in rows if r["level_json"] != "FridgeMagnet"]
    distinct = sorted({(r["level_json"], r["tool"], float(r["x"]), float(r["y"])) for r in rows})
    if per_level is None and total is None:
        return distinct
    rng = random.Random(seed)
    if per_level is not None:
        out = []
        for name in sorted({d[0] for d in distinct}):
            mine = [d for d in distinct if d[0] == name]
            out += rng.sample(mine, min(per_level, len(mine)))
        return out
    return rng.sample(distinct, total)


def median_ms(samples: list[float]) -> float:
    return statistics.median(samples) * 1000


def timed(fn, *args, **kw) -> float:
    t0 = time.perf_counter()
    fn(*args, **kw)
    return time.perf_counter() - t0


_stock: Engine | None = None


def stock_engine() -> Engine:
    """A worker running the core on unpatched chipmunk-js 6.1.1 (dist/vtcore-stock.js)."""
    global _stock
    if _stock is None:
        _stock = Engine(bundle=bundle_path(stock=True))
    return _stock


def bare_chipmunk(level, tool, pos) -> None:
    """Stock chipmunk-js stepping the same scene for the full 20 s (2,200 steps), no rules."""
    key, d = level.engine_payload()
    stock_engine().request("bare", level_key=key, level_dict=d, jobs=[{"tool": tool, "pos": list(pos)}])


def simulate_on_stock(level, tool, pos) -> None:
    """The engine's own simulate (rules, fast paths, bridge) on stock chipmunk-js."""
    key, d = level.engine_payload()
    stock_engine().request(
        "simulate",
        level_key=key,
        level_dict=d,
        jobs=[{"tool": tool, "pos": list(pos)}],
        options=core_options(20.0, True, False),
    )


def pymunk_scene(level, tool, pos):
    """The same bodies and shapes in pymunk 7 (Chipmunk 7), as the engine builds them."""
    import pymunk

    space = pymunk.Space()
    space.gravity = (0, -level.world.gravity)
    for rec in describe(level, tool, pos):
        if rec["dynamic"]:
            body = pymunk.Body(rec["mass"], rec["moment"])
            body.position = tuple(rec["position"])
            space.add(body)
        else:
            body = space.static_body
        for s in rec["shapes"]:
            if s["sensor"]:
                continue
            if s["type"] == "poly":
                v = s["verts"]
                shape = pymunk.Poly(body, [(v[i], v[i + 1]) for i in range(0, len(v), 2)])
            else:
                shape = pymunk.Circle(body, s["radius"], tuple(s["center"]))
            shape.friction = s["friction"]
            shape.elasticity = s["elasticity"]
            space.add(shape)
    return space


def bare_pymunk(level, tool, pos) -> None:
    space = pymunk_scene(level, tool, pos)
    for _ in range(2200):
        space.step(0.01)


def load(name: str):
    return load_level(level_files()[name])
