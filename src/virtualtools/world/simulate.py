"""Simulating placements: the one request path from Python to the JS core.

``simulate_many`` checks every argument, deals the placements into chunks (one engine request
each) and runs the chunks on an executor; ``simulate`` is ``simulate_many`` with one placement,
so the two share their defaults. ``check_many`` asks the placement rule about many placements
at once, ``check_placement``/``is_legal`` about one. Jobs are pure (level + placements + noise +
seeds -> outcomes), so every executor gives the same results.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from ..errors import EngineError, PlacementError
from .bridge import engine
from .executors import resolve_executor
from .level import Level
from .native import engine as core_engine
from .noise import NoiseModel
from .outcome import IllegalReason, Legality, Outcome

Action = tuple[str | None, Sequence[float]]
MAX_TIME = 600.0  # world seconds; the JS core refuses more (js/simulate.js)
SEED_LIMIT = 2**32
CHUNKS_PER_WORKER = 2
# Placements per engine request at most: a progress callback fires at least this often, and
# the cost of a request (~0.3 ms) stays below 0.1% of the work it carries.
MAX_CHUNK = 256


def _position(position: Any) -> tuple[float, float]:
    # The common case first, cheaply: an SSUP run checks some 20,000 placements, so the general
    # checks below cost about as much as the engine's answer (measured).
    if type(position) is tuple and len(position) == 2:
        x, y = position
        if type(x) is float and type(y) is float and math.isfinite(x) and math.isfinite(y):
            return x, y
    if isinstance(position, str | bytes) or not hasattr(position, "__len__") or len(position) != 2:
        raise PlacementError(f"a position is two numbers (x, y), got {position!r}")
    out = []
    for v in position:
        if isinstance(v, bool | np.bool_) or not isinstance(v, numbers.Real):
            raise PlacementError(f"a position is two real numbers (x, y), got {position!r}")
        out.append(float(v))
    if not (math.isfinite(out[0]) and math.isfinite(out[1])):
        raise PlacementError(f"a position must be finite, got {position!r}")
    return out[0], out[1]


def _tool(level: Level, tool: Any) -> str:
    if not isinstance(tool, str) or tool not in level.tools:
        name = f"level {level.name!r}" if level.name else "the level"
        raise PlacementError(f"{name} has no tool {tool!r}; its tools are {list(level.tools)}")
    return tool


def _job(level: Level, action: Any) -> dict[str, Any]:
    try:
        tool, pos = action
    except (TypeError, ValueError):
        raise PlacementError(f"a placement is (tool, (x, y)), got {action!r}") from None
    x, y = _position(pos)
    # tool None: the level with no action (the reward's baseline).
    return {"tool": None if tool is None else _tool(level, tool), "pos": [x, y]}


def _seed(s: Any) -> int:
    if isinstance(s, bool | np.bool_) or not isinstance(s, numbers.Integral) or not 0 <= int(s) < SEED_LIMIT:
        raise PlacementError(f"a seed is an integer in [0, 2**32), got {s!r}")
    return int(s)


def job_seeds(seeds: int | Sequence[int] | None, n: int) -> list[int]:
    """Per-simulation 32-bit seeds: a list is used as is; an int (default 0) is expanded with
    numpy's SeedSequence into ``n`` independent seeds."""
    if seeds is None or isinstance(seeds, numbers.Integral):
        base = _seed(0 if seeds is None else seeds)
        return [int(s) for s in np.random.SeedSequence(base).generate_state(n, dtype=np.uint32)]
    if isinstance(seeds, str | bytes) or not hasattr(seeds, "__len__"):
        raise PlacementError(f"seeds is an integer or one integer per placement, got {seeds!r}")
    out = [_seed(s) for s in seeds]
    if len(out) != n:
        raise PlacementError(f"got {len(out)} seeds for {n} placements")
    return out


def core_options(max_time: float, stop_early: bool, record_path: bool, final_state: bool = True) -> dict[str, Any]:
    """The run options of an engine request, checked."""
    if isinstance(max_time, bool) or not isinstance(max_time, numbers.Real) or not 0 < max_time <= MAX_TIME:
        raise PlacementError(f"max_time must be a number of world seconds in (0, {MAX_TIME:g}], got {max_time!r}")
    return {
        "maxTime": float(max_time),
        "stopEarly": bool(stop_early),
        "recordPath": bool(record_path),
        "finalState": bool(final_state),
    }


def run_chunk(payload: tuple[str, dict, list[dict], dict, float | None]) -> list[dict]:
    """One chunk in whichever process runs it; the level is prepared once per worker."""
    key, level_dict, jobs, options, timeout = payload
    reply = core_engine().request(
        "simulate", level_key=key, level_dict=level_dict, jobs=jobs, options=options, timeout=timeout
    )
    return reply["results"]


def simulate_many(
    level: Level,
    actions: Sequence[Action],
    noise: NoiseModel | None = None,
    seeds: int | Sequence[int] | None = None,
    *,
    executor: Any = None,
    path: bool = False,
    final_state: bool = True,
    max_time: float = 20.0,
    stop_early: bool = True,
    timeout: float | None = None,
    chunk_size: int | None = None,
    progress: Callable[[int], None] | None = None,
) -> list[Outcome]:
    """Simulate ``actions`` -- (tool name, (x, y)) pairs, world coordinates with y up, the
    tool's own origin; tool None runs the level with nothing placed -- on ``level``, until
    success or ``max_time`` world seconds; outcomes come back in order.

    With ``noise``, simulation i uses seed ``seeds[i]`` (a list of integers in [0, 2**32)), or
    one of the seeds expanded from an integer (default 0), so a batch is reproducible on any
    executor. ``executor``: None or "serial" (this process), "pool" or an int (a local process
    pool), "ray", or any object with ``map`` and ``workers``. ``path`` records the trajectory
    (every 0.1 world-s); ``final_state`` the final pose of every dynamic object.
    ``stop_early`` ends runs whose result is decided (every body at rest, no goal timer
    running) and reports them at the time-out, as the full run would end; it never changes an
    outcome on the published human placements (see docs/engine.md). ``timeout`` bounds the
    wall-clock seconds of each engine request (raises :class:`EngineError`, the engine stays
    usable). ``progress(n)`` is called as each group of n simulations completes.
    """
    if noise is not None and not isinstance(noise, NoiseModel):
        raise PlacementError(f"noise must be a NoiseModel or None, got {noise!r}")
    if isinstance(actions, str | bytes) or not hasattr(actions, "__iter__"):
        raise PlacementError(f"actions is a sequence of (tool, (x, y)) placements, got {actions!r}")
    jobs = [_job(level, a) for a in actions]
    seed_list = job_seeds(seeds, len(jobs))
    options = core_options(max_time, stop_early, path, final_state)
    if timeout is not None and (isinstance(timeout, bool) or not isinstance(timeout, numbers.Real) or not timeout > 0):
        raise PlacementError(f"timeout must be a positive number of seconds, got {timeout!r}")
    timeout = None if timeout is None or timeout == math.inf else float(timeout)
    if chunk_size is not None and (not isinstance(chunk_size, int) or isinstance(chunk_size, bool) or chunk_size < 1):
        raise PlacementError(f"chunk_size must be a positive integer, got {chunk_size!r}")
    if noise is not None and not noise.is_zero:
        core = noise.to_core()
        for job, s in zip(jobs, seed_list):
            job["noise"] = core
            job["seed"] = s
    if not jobs:
        return []
    key, d = level.engine_payload()
    ex = resolve_executor(executor)
    workers = max(1, int(getattr(ex, "workers", 1)))
    # Simulations differ in length (success, early stop, full 20 s), so jobs are dealt round
    # robin into a few chunks per worker: balanced work, one request per chunk.
    n_chunks = 1 if workers == 1 else min(len(jobs), workers * CHUNKS_PER_WORKER)
    n_chunks = max(n_chunks, -(-len(jobs) // (chunk_size or MAX_CHUNK)))
    chunks = [(key, d, jobs[i::n_chunks], options, timeout) for i in range(n_chunks)]
    out: list[Outcome | None] = [None] * len(jobs)
    try:
        for i, results in enumerate(ex.map(run_chunk, chunks)):
            for j, r in zip(range(i, len(jobs), n_chunks), results):
                out[j] = Outcome.from_core(r, with_path=path)
            if progress:
                progress(len(results))
    except EngineError as e:
        raise EngineError(f"simulating on level {level.name or key[:12]!r}: {e}") from None
    return out  # type: ignore[return-value]


def simulate(
    level: Level,
    tool: str,
    position: Sequence[float],
    *,
    noise: NoiseModel | None = None,
    seed: int | None = None,
    path: bool = False,
    final_state: bool = True,
    max_time: float = 20.0,
    stop_early: bool = True,
    timeout: float | None = None,
) -> Outcome:
    """One placement: ``simulate_many(level, [(tool, position)], noise, seed, ...)[0]``, with
    the same defaults and the same meaning of every argument."""
    return simulate_many(
        level,
        [(tool, position)],
        noise,
        seed,
        path=path,
        final_state=final_state,
        max_time=max_time,
        stop_early=stop_early,
        timeout=timeout,
    )[0]


def simulate_no_action(level: Level, **options: Any) -> Outcome:
    """The level run with no tool placed (the reward's baseline); options as :func:`simulate`."""
    return simulate(level, None, (0.0, 0.0), **options)  # type: ignore[arg-type]


LEGALITY_RULES = ("chipmunk7", "exact")


def check_many(
    level: Level, actions: Sequence[Action], *, rule: str = "chipmunk7", timeout: float | None = None
) -> list[Legality]:
    """The placement rule for many placements (no physics): inside the world, and touching
    nothing -- solids, goal areas, container interiors, blocks (ORIGINAL-SEMANTICS §4.3).

    ``rule="chipmunk7"`` (the default) decides "touching" as the authors' pipeline did, with
    Chipmunk 7's shape query on the tool as a polygon of radius 1e-6 px (it reproduces every
    recorded human outcome); ``rule="exact"`` uses exact geometry (within 1e-6 px). See
    docs/engine.md.
    """
    if rule not in LEGALITY_RULES:
        raise PlacementError(f"rule must be one of {list(LEGALITY_RULES)}, got {rule!r}")
    jobs = [_job(level, a) for a in actions]
    if any(j["tool"] is None for j in jobs):
        raise PlacementError("check_many needs a tool for every placement")
    key, d = level.engine_payload()
    out: list[Legality] = []
    try:
        for i in range(0, len(jobs), 4 * MAX_CHUNK):
            batch = jobs[i : i + 4 * MAX_CHUNK]
            reply = core_engine().request("legal", key, d, jobs=batch, rule=rule, timeout=timeout)
            out += [
                Legality(r["legal"], IllegalReason(r["reason"]) if r["reason"] else None, r["object"])
                for r in reply["results"]
            ]
    except EngineError as e:
        raise EngineError(f"checking placements on level {level.name or key[:12]!r}: {e}") from None
    return out


def check_positions(
    level: Level, tool: str, positions: Any, *, rule: str = "chipmunk7", reasons: bool = False
) -> tuple[np.ndarray, list[IllegalReason | None] | None, list[str | None] | None]:
    """:func:`check_many` for one tool at many positions (an (n, 2) array), as arrays: whether
    each is legal and, with ``reasons``, each one's reason and blocking object (None where
    legal; else None for both). The same verdicts, without a request and a :class:`Legality`
    per placement: SSUP's prior makes some 20,000 checks a run. On the native core it is one
    call; on the node core, :func:`check_many`."""
    if rule not in LEGALITY_RULES:
        raise PlacementError(f"rule must be one of {list(LEGALITY_RULES)}, got {rule!r}")
    tool = _tool(level, tool)
    try:
        xy = np.asarray(positions, dtype=np.float64)
    except (TypeError, ValueError):
        raise PlacementError(f"positions must be an (n, 2) array of numbers, got {positions!r}") from None
    if xy.ndim != 2 or xy.shape[1] != 2:
        raise PlacementError(f"positions must be an (n, 2) array of (x, y), got shape {xy.shape}")
    if not np.isfinite(xy).all():
        raise PlacementError("a position must be finite; positions holds NaN or infinity")
    eng = core_engine()
    if not hasattr(eng, "check_xy"):  # the node core: the requests check_many makes
        checks = check_many(level, [(tool, (x, y)) for x, y in xy.tolist()], rule=rule)
        legal = np.array([c.legal for c in checks], bool)
        if not reasons:
            return legal, None, None
        return legal, [c.reason for c in checks], [c.blocker for c in checks]
    key, d = level.engine_payload()
    try:
        legal, why, blocker = eng.check_xy(key, d, tool, xy, rule, reasons=reasons)
    except EngineError as e:
        raise EngineError(f"checking placements on level {level.name or key[:12]!r}: {e}") from None
    if not reasons:
        return legal, None, None
    return legal, [None if w is None else IllegalReason(w) for w in why], blocker


def check_placement(level: Level, tool: str, position: Sequence[float], *, rule: str = "chipmunk7") -> Legality:
    """The placement rule for one placement; see :func:`check_many`."""
    return check_many(level, [(tool, position)], rule=rule)[0]


def is_legal(level: Level, tool: str, position: Sequence[float]) -> bool:
    """Whether the placement rule accepts the placement."""
    return check_placement(level, tool, position).legal


def describe(level: Level, tool: str | None = None, position: Sequence[float] = (0.0, 0.0)) -> list[dict[str, Any]]:
    """The bodies the engine builds (mass, moment, position, shapes in body coordinates), with
    the tool placed when given: for inspecting a level and for testing the construction."""
    x, y = _position(position)
    key, d = level.engine_payload()
    t = _tool(level, tool) if tool is not None else None
    return engine().request("describe", level_key=key, level_dict=d, tool=t, pos=[x, y])["bodies"]
