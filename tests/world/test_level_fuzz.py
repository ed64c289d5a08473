"""Seeded fuzzing of level files: real levels with keys dropped, types changed, NaN, ±∞, huge,
negative and empty values, wrong nesting and renamed keys. Every case must end in a valid
Level or a VirtualToolsError (never another exception, never a hang), and a sample of the
valid mutants must simulate without an error: an EngineError there means the validator let
through a level the engine cannot run."""

from __future__ import annotations

import copy
import json
import math
import random
import signal
from contextlib import contextmanager
from pathlib import Path

import pytest

from virtualtools import VirtualToolsError, load_level
from virtualtools.world import Level, check_placement, simulate, simulate_no_action

SUITE = Path(__file__).parents[2] / "src" / "virtualtools" / "levels" / "suite"
SHARED = Path(__file__).resolve().parents[2] / ".." / "shared" / "tool-games" / "levels"
SEED = 20261215
CASES = 8000
SIMULATED = 120
CASE_SECONDS = 10  # a hang guard, far above what a case takes

VALUES = [
    math.nan,
    math.inf,
    -math.inf,
    1e308,
    -1e308,
    1e12,
    -1e12,
    10**30,
    -1,
    0,
    0.5,
    1,
    599.5,
    True,
    None,
    "",
    "12",
    "-3.5",
    "abc",
    "PLACED",
    [],
    {},
    [0],
    [[0, 0]],
    [[[0, 0], [0, 1], [1, 1], [1, 0]]],
    {"type": "Ball"},
]


def sources() -> list[dict]:
    files = sorted(SUITE.glob("*.json")) + sorted(SHARED.glob("*/*.json"))
    return [json.loads(f.read_text(encoding="utf-8")) for f in files]


def paths(doc) -> list[tuple]:
    """Every place in the document (meta counts as one place: it is mostly data)."""
    out, stack = [], [((), doc)]
    while stack:
        path, v = stack.pop()
        out.append(path)
        if path == ("meta",) or len(path) > 40:
            continue
        items = v.items() if isinstance(v, dict) else enumerate(v) if isinstance(v, list) else ()
        for k, x in items:
            stack.append(((*path, k), x))
    return out


def get(doc, path):
    for k in path:
        doc = doc[k]
    return doc


def mutate(doc, rng: random.Random) -> str:
    path = rng.choice([p for p in paths(doc) if p])
    parent, key = get(doc, path[:-1]), path[-1]
    value = parent[key]
    kind = rng.choice(["drop", "value", "value", "wrap", "unwrap", "negate", "scale", "swap", "rename", "nest"])
    if kind == "drop" and isinstance(parent, dict):
        del parent[key]
    elif kind == "drop":
        parent.pop(key)
    elif kind == "wrap":
        parent[key] = [value]
    elif kind == "unwrap" and isinstance(value, list | dict) and value:
        parent[key] = next(iter(value.values())) if isinstance(value, dict) else value[0]
    elif kind in ("negate", "scale") and isinstance(value, int | float) and not isinstance(value, bool):
        parent[key] = -value if kind == "negate" else value * rng.choice([1e6, 1e-6, 1e300, 3])
    elif kind == "swap" and isinstance(value, list) and len(value) > 1:
        i, j = rng.sample(range(len(value)), 2)
        value[i], value[j] = value[j], value[i]
    elif kind == "rename" and isinstance(parent, dict):
        parent[rng.choice(["PLACED", "", "Goal", "Ball", "obj1", "meta"])] = parent.pop(key)
    elif kind == "nest":
        for _ in range(rng.choice([3, 40, 300])):
            value = [value]
        parent[key] = value
    else:
        parent[key] = copy.deepcopy(rng.choice(VALUES))
    return f"{kind} at {'.'.join(map(str, path))[:120]}"


@contextmanager
def deadline(seconds: int, what: str):
    def fail(*_):
        raise TimeoutError(f"no answer within {seconds} s: {what}")

    old = signal.signal(signal.SIGALRM, fail)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def one_case(doc, how: int, tmp: Path) -> Level | None:
    """Level.from_dict, or (two cases in ten) a file in UTF-8 or Latin-1 read by load_level."""
    if how > 1:
        return Level.from_dict(doc, source="fuzz")
    f = tmp / "case.json"
    if isinstance(doc, dict):
        doc["sucText"] = "Mettez la balle dans le but — vite"
    text = json.dumps(doc, ensure_ascii=False)  # NaN and Infinity as the literals Python writes
    f.write_bytes(text.encode("utf-8" if how == 0 else "latin-1", errors="replace"))
    return load_level(f)


def test_mutated_levels_load_or_fail_with_a_virtualtools_error(tmp_path):
    rng = random.Random(SEED)
    docs = sources()
    bad: list[str] = []
    valid: list[tuple[str, Level]] = []
    for case in range(CASES):
        doc = copy.deepcopy(rng.choice(docs))
        if rng.random() < 0.9:
            doc.pop("meta", None)  # keeps the cases cheap; meta is one place among many anyway
        hows = [mutate(doc, rng) for _ in range(rng.choice([1, 1, 1, 2, 3]))]
        what = f"case {case}: {'; '.join(hows)}"
        try:
            with deadline(CASE_SECONDS, what):
                level = one_case(doc, rng.randrange(10), tmp_path)
        except VirtualToolsError:
            continue
        except RecursionError:
            bad.append(f"{what}: RecursionError")
            continue
        except Exception as e:  # noqa: BLE001 - any other exception is what this test looks for
            bad.append(f"{what}: {type(e).__name__}: {e}")
            continue
        valid.append((what, level))
    assert not bad, f"{len(bad)} cases ended in a raw exception:\n" + "\n".join(bad[:20])
    assert len(valid) > CASES // 20, "the mutations should leave some levels valid"
    print(f"{len(valid)} of {CASES} mutants are valid levels")
    simulate_some(valid, rng)


def simulate_some(valid: list[tuple[str, Level]], rng: random.Random) -> None:
    bad = []
    for what, level in rng.sample(valid, min(SIMULATED, len(valid))):
        tool = rng.choice(list(level.tools))
        pos = (rng.uniform(0, level.world.dims[0]), rng.uniform(0, level.world.dims[1]))
        try:
            simulate_no_action(level, max_time=3)
            check_placement(level, tool, pos)
            simulate(level, tool, pos, max_time=3, path=False)
        except VirtualToolsError as e:
            if type(e).__name__ == "EngineError":
                bad.append(f"{what}: {e}")
        except Exception as e:  # noqa: BLE001
            bad.append(f"{what}: {type(e).__name__}: {e}")
    assert not bad, f"{len(bad)} valid levels failed to simulate:\n" + "\n".join(bad[:20])


@pytest.mark.parametrize("seed", range(3))
def test_valid_mutants_simulate(seed):
    """Mutations that keep a level valid (moves, material changes within range) simulate."""
    rng = random.Random(SEED + seed)
    level = Level.from_dict(rng.choice(sources()))
    for name, obj in [(n, o) for n, o in level.objects.items() if not n.startswith("_")][:6]:
        if obj.TYPE == "Ball":
            x, y = obj.position
            level = level.with_object(name, obj.replace(position=(x + rng.uniform(-20, 20), y), friction=rng.random()))
        elif obj.TYPE == "Poly":
            level = level.with_object(name, obj.replace(elasticity=rng.random(), density=rng.choice([0, 1, 5])))
    out = simulate_no_action(level, max_time=3)
    assert out.legal and (out.success or out.time == pytest.approx(3, abs=0.01))
