"""The two ways to drive the JS core from Python, on the same placements and the same bundle:
the persistent node worker virtualtools uses, and V8 embedded in the Python process
(`pip install mini-racer`, not a dependency of virtualtools).

    .venv/bin/python benchmarks/bridges.py [--placements 60]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

from common import human_placements, load
from virtualtools import simulate
from virtualtools.world.bridge import bundle_path


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--placements", type=int, default=60)
    args = ap.parse_args()
    try:
        from py_mini_racer import MiniRacer
    except ImportError:
        raise SystemExit("this benchmark needs mini-racer: .venv/bin/pip install mini-racer") from None
    ctx = MiniRacer()
    ctx.eval(bundle_path().read_text())
    placements = human_placements(total=args.placements, seed=3)
    levels = {n: load(n) for n in {p[0] for p in placements}}
    for n, lv in levels.items():
        ctx.eval(f"var L_{n} = VTCore.prepareLevel({lv.to_json()});")
    node_t, racer_t, same = [], [], 0
    for n, tool, x, y in placements:
        t0 = time.perf_counter()
        a = simulate(levels[n], tool, (x, y), path=False)
        node_t.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        r = json.loads(ctx.eval(f"JSON.stringify(VTCore.simulate(L_{n}, '{tool}', [{x}, {y}], {{}}))"))
        racer_t.append(time.perf_counter() - t0)
        same += (r["success"], r["time"], r["min_distance"]) == (a.success, a.time, a.min_distance)
    print(f"{len(placements)} human placements, median ms per placement:")
    print(f"  node worker        {statistics.median(node_t) * 1000:6.2f}")
    print(f"  embedded V8        {statistics.median(racer_t) * 1000:6.2f}")
    print(f"  identical outcomes {same}/{len(placements)}")


if __name__ == "__main__":
    main()
