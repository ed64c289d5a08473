"""Simulation speed (issue: noisy simulation, batches and scale).

    .venv/bin/python benchmarks/simulation.py [--placements 200] [--rounds 5] [--batch 2000] [--repeats 3]

1. Per placement, one core, side by side in this run: the deterministic engine (the native core
   when it is built, else the node worker: rules, fast paths, engine speed patches), the same on
   the node worker (VT_ENGINE=node), the same placement with SSUP's collision noise, the engine
   on stock chipmunk-js (no speed patches), and two references that step the same scene for the
   full 20 s with no rules: a bare loop of stock chipmunk-js and one of pymunk 7.
2. Throughput of simulate_many on a batch of noisy simulations: serial, the process pool on all
   cores, and Ray on a local cluster; the outcomes must be identical.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from collections import defaultdict

from common import bare_chipmunk, bare_pymunk, human_placements, load, median_ms, simulate_on_stock, timed
from virtualtools import NoiseModel, simulate, simulate_many
from virtualtools.world.executors import ProcessPool, resolve_executor


def on_node(fn, *args, **kwargs):
    """``fn`` on the node worker (VT_ENGINE=node), whatever the default engine is."""
    old = os.environ.get("VT_ENGINE")
    os.environ["VT_ENGINE"] = "node"
    try:
        return fn(*args, **kwargs)
    finally:
        if old is None:
            del os.environ["VT_ENGINE"]
        else:
            os.environ["VT_ENGINE"] = old


def engine_name() -> str:
    """Which core the default workloads run on."""
    from virtualtools.world import native

    return "native core" if type(native.engine()).__name__ == "NativeEngine" else "node core"


def per_placement(n: int, rounds: int = 5) -> None:
    """Every placement is run once per round by each workload; a placement's figure is its
    median over rounds (the first round, with V8 still compiling for each new level, counts
    like the others)."""
    placements = human_placements(total=n, seed=1)
    noise = NoiseModel.paper()
    levels = {name: load(name) for name in {p[0] for p in placements}}
    workloads = {
        "det": lambda lv, t, p, i: simulate(lv, t, p, path=False),
        "node": lambda lv, t, p, i: on_node(simulate, lv, t, p, path=False),
        "noisy": lambda lv, t, p, i: simulate_many(lv, [(t, p)], noise, [i]),
        "stock": lambda lv, t, p, i: simulate_on_stock(lv, t, p),
        "bare": lambda lv, t, p, i: bare_chipmunk(lv, t, p),
        "pymunk": lambda lv, t, p, i: bare_pymunk(lv, t, p),
    }
    times = {k: [[] for _ in placements] for k in workloads}
    name, tool, x, y = placements[0]
    for fn in workloads.values():  # start the workers
        fn(levels[name], tool, (x, y), 0)
    order = list(workloads)
    for r in range(rounds):
        # The workloads take turns on blocks of 10 placements, in an order rotating with the
        # round: side by side, so load on the machine hits all alike, while each runs as it
        # would in use, call after call (a worker called right after another ran is slower).
        turn = order[r % len(order) :] + order[: r % len(order)]
        for start in range(0, n, 10):
            for k in turn:
                for i in range(start, min(start + 10, n)):
                    name, tool, x, y = placements[i]
                    times[k][i].append(timed(workloads[k], levels[name], tool, (x, y), i))
    per = {k: [statistics.median(t) for t in times[k]] for k in workloads}
    d, j, z, s, b, p = (median_ms(per[k]) for k in workloads)
    # The same ratios placement by placement (each measured next to its reference): less
    # sensitive to the machine's load drifting during the run.
    paired = {r: statistics.median(x / y for x, y in zip(per["det"], per[r])) for r in ("node", "bare", "pymunk")}
    print(f"{n} human placements on the 20 paper levels, one core, medians over placements of {rounds} rounds:")
    print(f"  deterministic engine      {d:7.2f} ms   ({engine_name()})")
    print(f"  the same on the node core {j:7.2f} ms   engine / node = {d / j:.3f}   per placement {paired['node']:.3f}")
    print(f"  noisy (0.2 / 0.2)         {z:7.2f} ms   = {z / d:.2f} x deterministic")
    print(f"  engine, stock chipmunk-js {s:7.2f} ms   speed patches save {1 - j / s:.0%} (node core)")
    print(f"  bare chipmunk-js, 20 s    {b:7.2f} ms   engine / bare = {d / b:.3f}", end="")
    print(f"   per placement {paired['bare']:.3f}")
    print(f"  bare pymunk 7, 20 s       {p:7.2f} ms   engine / bare pymunk = {d / p:.3f}", end="")
    print(f"   per placement {paired['pymunk']:.3f}")


def throughput(batch: int, level_name: str = "Catapult", repeats: int = 3) -> None:
    """One simulate_many call of ``batch`` noisy simulations (human placements on one level,
    several seeds each), then the same spread over every paper level (one call per level)."""
    noise = NoiseModel.paper()
    mine = [p for p in human_placements(per_level=10_000, seed=2) if p[0] == level_name]
    one_level = [(tool, (x, y)) for _, tool, x, y in mine] * (batch // len(mine) + 1)
    one_level = one_level[:batch]
    placements = human_placements(total=batch // 10, seed=2)
    by_level = defaultdict(list)
    for name, tool, x, y in placements:
        by_level[name].extend([(tool, (x, y))] * 10)
    levels = {name: load(name) for name in set(by_level) | {level_name}}

    def run(executor, spread):
        t0 = time.perf_counter()
        if spread:
            outs = [
                o
                for n, acts in sorted(by_level.items())
                for o in simulate_many(levels[n], acts, noise, 7, executor=executor)
            ]
        else:
            outs = simulate_many(levels[level_name], one_level, noise, seeds=7, executor=executor)
        return time.perf_counter() - t0, [(o.success, o.time, o.min_distance) for o in outs]

    pool = ProcessPool()
    ray_ex = resolve_executor("ray")
    for spread in (False, True):
        run(pool, spread)  # start the workers and load the levels in them
        run(ray_ex, spread)
        rates = {"serial": [], "pool": [], "ray": []}
        ratios = {"pool": [], "ray": []}
        identical = True
        for _ in range(repeats):  # serial, pool and Ray in turn, so load hits them alike
            t_serial, serial = run(None, spread)
            t_pool, pooled = run(pool, spread)
            t_ray, rayed = run(ray_ex, spread)
            identical &= pooled == serial and rayed == serial
            n = len(serial)
            for k, t in (("serial", t_serial), ("pool", t_pool), ("ray", t_ray)):
                rates[k].append(n / t)
            ratios["pool"].append(t_serial / t_pool)
            ratios["ray"].append(t_serial / t_ray)
        med = statistics.median
        where = f"over {len(by_level)} levels, one call per level" if spread else f"in one call on {level_name}"
        print(f"{n} noisy simulations {where}, {os.cpu_count()} cores, medians of {repeats} runs:")
        print(f"  serial   {med(rates['serial']):7.1f} sims/s")
        for k in ("pool", "ray"):
            each = " ".join(f"{r:.2f}" for r in ratios[k])
            print(f"  {k:<6}   {med(rates[k]):7.1f} sims/s   = {med(ratios[k]):.2f} x serial   (runs: {each})")
        print(f"  identical outcomes on every executor: {identical}")
    pool.close()


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--placements", type=int, default=200)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--batch", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    per_placement(args.placements, args.rounds)
    throughput(args.batch, repeats=args.repeats)


if __name__ == "__main__":
    main()
