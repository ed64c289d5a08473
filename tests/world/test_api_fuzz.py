"""Random arguments to the public API end in a result or a VirtualToolsError, quickly -- never
another exception, a hang or a worker left behind."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from handmade import cup, make_level
from virtualtools import (
    NoiseModel,
    Outcome,
    VirtualToolsError,
    check_many,
    reward,
    simulate,
    simulate_many,
)
from virtualtools.world.bridge import engine

CASES = 3000


def level():
    return make_level(
        {
            "Cup": cup(400, 500, 100),
            "Ball": {"type": "Ball", "color": "red", "density": 1, "position": [300, 300], "radius": 15},
        },
        {"type": "SpecificInGoal", "goal": "Cup", "obj": "Ball", "duration": 1},
    )


def numbers(rng: np.random.Generator):
    return rng.choice(
        np.array(
            [0, 1, -1, 0.5, 300, 599.5, 600, 601, -1e9, 1e300, math.nan, math.inf, -math.inf, 2**32, 2**64, 1e-300],
            dtype=object,
        )
    )


def anything(rng: np.random.Generator, depth: int = 0):
    kind = rng.integers(0, 12 if depth < 2 else 8)
    if kind == 0:
        return None
    if kind == 1:
        return bool(rng.integers(2))
    if kind in (2, 3):
        return numbers(rng)
    if kind == 4:
        return int(rng.integers(-5, 10))
    if kind == 5:
        return str(rng.choice(["obj1", "obj2", "obj9", "", "12", "PLACED", "1,2"]))
    if kind == 6:
        return np.float64(numbers(rng)) if isinstance(numbers(rng), float) else np.int64(rng.integers(-3, 700))
    if kind == 7:
        return (float(rng.uniform(0, 600)), float(rng.uniform(0, 600)))
    if kind == 8:
        return [anything(rng, depth + 1) for _ in range(rng.integers(0, 4))]
    if kind == 9:
        return tuple(anything(rng, depth + 1) for _ in range(rng.integers(0, 4)))
    if kind == 10:
        return {"x": anything(rng, depth + 1)}
    return object()


def action(rng: np.random.Generator):
    if rng.random() < 0.6:
        tool = str(rng.choice(["obj1", "obj2", "obj3"]))
        return (tool, (float(rng.uniform(-50, 650)), float(rng.uniform(-50, 650))))
    return anything(rng)


def call(rng: np.random.Generator, lv) -> object:
    which = rng.integers(0, 6)
    kw: dict = {}
    for name in ("max_time", "stop_early", "path", "final_state", "timeout"):
        if rng.random() < 0.15:
            kw[name] = anything(rng)
    if "max_time" not in kw:
        kw["max_time"] = float(rng.choice([0.5, 1.0, 3.0]))
    if which == 0:
        return simulate(lv, anything(rng) if rng.random() < 0.2 else "obj1", anything(rng), **kw)
    if which == 1:
        noise = NoiseModel.paper() if rng.random() < 0.5 else anything(rng)
        seeds = anything(rng) if rng.random() < 0.5 else int(rng.integers(0, 2**32))
        acts = [action(rng) for _ in range(rng.integers(0, 5))] if rng.random() < 0.8 else anything(rng)
        return simulate_many(lv, acts, noise, seeds, **kw)
    if which == 2:
        return check_many(lv, [action(rng) for _ in range(rng.integers(0, 5))])
    if which == 3:
        return NoiseModel(**{str(rng.choice(["collision_direction", "gravity", "object_density"])): anything(rng)})
    if which == 4:
        out = simulate(lv, "obj1", (float(rng.uniform(0, 600)), float(rng.uniform(0, 600))), max_time=1.0)
        return reward(lv, out, anything(rng) if rng.random() < 0.5 else None)
    pos = (float(rng.uniform(-50, 650)), float(rng.uniform(-50, 650))) if rng.random() < 0.5 else anything(rng)
    return simulate(lv, str(rng.choice(["obj1", "obj2"])), pos, **kw)


def test_random_api_arguments_end_in_a_result_or_a_virtualtools_error():
    rng = np.random.default_rng(20261215)
    lv = level()
    kinds: dict[str, int] = {}
    for case in range(CASES):
        t0 = time.monotonic()
        try:
            out = call(rng, lv)
            kinds["ok"] = kinds.get("ok", 0) + 1
            if isinstance(out, list):
                assert all(isinstance(o, Outcome) or hasattr(o, "legal") for o in out)
        except VirtualToolsError:
            kinds["error"] = kinds.get("error", 0) + 1
        except Exception as e:  # noqa: BLE001 - the point of the test
            pytest.fail(f"case {case}: {type(e).__name__}: {e}")
        assert time.monotonic() - t0 < 10, f"case {case} took too long"
    assert kinds.get("ok", 0) > CASES // 10 and kinds.get("error", 0) > CASES // 10, kinds
    # One worker serves this process, and it still answers.
    assert engine().request("hello")["ok"]
