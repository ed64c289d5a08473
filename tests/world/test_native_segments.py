"""Segment shapes in the native core, against the node worker, to the last bit (issue #27).

No generated template and no shared level has a segment, so each generated instance is
checked as generated and again with segments added at seeded random places: two static
segments (shelves) with a ball dropped on each (chipmunk-js's circle2segment), and two
dynamic segments (rods) that fall on polygons (seg2poly) and through other segments (seg2seg,
which finds no contact in chipmunk-js 6.1.1). On each level: the placement verdicts of both
rules on seeded random placements, and seeded random legal placements and the no-action run,
deterministic and noisy, with early stop and without (paths recorded) -- every field of every
answer, floats as bit patterns (the helpers of test_native_engine.py).
"""

from __future__ import annotations

import os
import random

import pytest
from test_native_engine import DEFAULT, NOISE_MODELS, key

from virtualtools.levels.generators import registry
from virtualtools.world import native
from virtualtools.world.bridge import engine

pytestmark = [pytest.mark.fidelity, pytest.mark.slow]

SEEDS = 4 if os.environ.get("VT_NATIVE_ALL") == "1" else 2  # instances per template
VERDICTS = 40  # random placements per level, each under both rules
RUNS = 4  # random legal placements per level, plus the no-action run


def with_segments(level, rng: random.Random):
    for i in range(2):
        x, y = rng.uniform(60, 540), rng.uniform(150, 500)
        dx, dy = rng.uniform(-120, 120), rng.uniform(-40, 40)
        shelf = {"type": "Segment", "p1": [x, y], "p2": [x + dx, y + dy], "width": rng.uniform(2, 12), "density": 0}
        ball = {"type": "Ball", "position": [x + dx / 2 + rng.uniform(-10, 10), y + dy / 2 + 30]}
        level = level.with_object(f"Shelf{i}", dict(shelf, color="black"))
        level = level.with_object(f"BallOn{i}", dict(ball, radius=rng.uniform(5, 15), color="red"))
    for i in range(2):
        x, y = rng.uniform(60, 540), rng.uniform(300, 560)
        dx, dy = rng.uniform(-60, 60), rng.uniform(-60, 60)
        rod = {"type": "Segment", "p1": [x, y], "p2": [x + dx, y + dy], "width": rng.uniform(3, 10), "color": "blue"}
        level = level.with_object(f"Rod{i}", rod)
    return level


@pytest.fixture(scope="module")
def generated():
    if not native.available():
        pytest.skip("the native extension vtnative is not built (make native)")
    out = []
    for name, template in registry().items():
        for seed in range(SEEDS):
            level = template.generate(seed)
            out.append((f"{name}/{seed}", level))
            out.append((f"{name}/{seed}+segments", with_segments(level, random.Random(f"{name}/{seed}"))))
    return out


def test_segment_levels_go_to_the_native_core(generated):
    with_seg = [lv for n, lv in generated if n.endswith("+segments")]
    assert with_seg and all(native.supports(lv.engine_payload()[1]) for lv in with_seg)


def test_generated_levels_with_segments_are_bit_identical(generated):
    total = 0
    differ = []
    for name, level in generated:
        nat = native.NativeLevel(level)
        rng = random.Random(name)
        tools = list(level.tools)
        k, d = level.engine_payload()
        pl = [(rng.choice(tools), rng.uniform(-5, 605), rng.uniform(-5, 605)) for _ in range(VERDICTS)]
        for rule in ("chipmunk7", "exact"):
            js = engine().request("legal", k, d, jobs=[{"tool": t, "pos": [x, y]} for t, x, y in pl], rule=rule)
            for (t, x, y), a in zip(pl, js["results"], strict=True):
                b = nat.check(t, (x, y), rule)
                total += 1
                if (a["legal"], a["reason"], a["object"]) != (b["legal"], b["reason"], b["object"]):
                    differ.append((name, rule, t, x, y))
        jobs = []
        while len(jobs) < RUNS:
            t, x, y = rng.choice(tools), rng.uniform(5, 595), rng.uniform(5, 595)
            if nat.check(t, (x, y))["legal"]:
                jobs.append({"tool": t, "pos": [x, y]})
        jobs.append({"tool": None, "pos": [0.0, 0.0]})
        noisy = [dict(j, noise=rng.choice(NOISE_MODELS), seed=rng.randrange(2**32)) for j in jobs]
        for batch in (jobs, noisy):
            for stop, rec in ((True, False), (False, True)):
                opts = dict(DEFAULT, stopEarly=stop, recordPath=rec)
                js = engine().request("simulate", k, d, jobs=batch, options=opts)["results"]
                for j, a in zip(batch, js, strict=True):
                    b = nat.simulate_core(
                        j["tool"], j["pos"], stop_early=stop, path=rec, noise=j.get("noise"), seed=j.get("seed", 0)
                    )
                    total += 1
                    if key(a) != key(b):
                        differ.append((name, stop, j))
    assert not differ, f"{total - len(differ)}/{total} identical; first differing: {differ[:3]}"
    assert total == len(registry()) * SEEDS * 2 * (2 * VERDICTS + 4 * (RUNS + 1))


def test_a_batch_in_one_call_gives_each_placements_result_in_order(generated):
    """simulate_many hands the native core the whole batch in one call (the GIL released for
    all of it): the same results, in the same order, as one call per placement."""
    name, level = next((n, lv) for n, lv in generated if n.endswith("+segments"))
    nat = native.NativeLevel(level)
    rng = random.Random(name)
    tools = list(level.tools)
    jobs = [(rng.choice(tools), rng.uniform(5, 595), rng.uniform(5, 595), None, 0) for _ in range(6)]
    jobs += [(t, x, y, NOISE_MODELS[3], 11) for t, x, y, _, _ in jobs[:3]] + [(None, 0.0, 0.0, None, 0)]
    batch = nat._lv.simulate_many(jobs, 20.0, False, True)
    one = [nat.simulate_core(t, (x, y), stop_early=False, path=True, noise=n, seed=s) for t, x, y, n, s in jobs]
    assert [key(a) for a in batch] == [key(b) for b in one]
