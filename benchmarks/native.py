"""The native port's stepping against the JS core's, side by side (issue #27, step 4).

    .venv/bin/python benchmarks/native.py [--placements 100] [--rounds 5] [--level SeeSaw]

Human placements of one level (distinct, legal), each built and stepped for 20 s (2,200 steps
of 0.01 s on the original clock, no rules, no noise), timed four ways in this run:

* ``js node``: the JS core's own build and stepping time inside node (native/reference.mjs:
  the core's space builder on the patched chipmunk-js, as dist/vtcore.js bundles it);
* ``js bridge``: the same stepping as Python pays for it through the node worker (the core's
  ``bare`` request, one request per placement, with its build and the round trip);
* ``native``: the extension's build and stepping as Python pays for it (one ``run`` call);
* ``native own``: the extension's build and stepping timed inside the extension;

and, for reference, the engine as used (``simulate``: rules, stop at success or when decided).
The workloads take turns on blocks of 10 placements in an order rotating with the round; a
placement's figure is its median over rounds, and the table gives medians over placements and
the median of the per-placement ratios. The final states of native and JS are compared too.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import statistics
import struct
import subprocess
import time
from pathlib import Path

from common import human_placements, load, median_ms
from virtualtools import simulate
from virtualtools.world import native
from virtualtools.world.bridge import Engine, node_executable

ROOT = Path(__file__).resolve().parents[1]


def thaw(o):
    if hasattr(o, "items"):
        return {k: thaw(v) for k, v in o.items()}
    if isinstance(o, list | tuple):
        return [thaw(v) for v in o]
    return o


class NodeReference:
    """native/reference.mjs --serve: the JS core's stepping, timed inside node."""

    def __init__(self, level) -> None:
        self.proc = subprocess.Popen(
            [node_executable(), str(ROOT / "native" / "reference.mjs"), "--serve"],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
            cwd=ROOT,
        )
        self.level = thaw(level.engine_payload()[1])
        self.sent = False

    def run(self, placements) -> list[dict]:
        req = {"key": "L", "placements": placements}
        if not self.sent:
            req["level"] = self.level
            self.sent = True
        self.proc.stdin.write(json.dumps(req) + "\n")
        self.proc.stdin.flush()
        return json.loads(self.proc.stdout.readline())["results"]

    def close(self) -> None:
        self.proc.stdin.close()
        self.proc.wait(timeout=10)


def bits(rows) -> list:
    return [[r[0]] + [struct.pack(">d", v).hex() for v in r[1:]] for r in rows]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--placements", type=int, default=100)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--level", default="SeeSaw")
    args = ap.parse_args()
    if not native.available():
        raise SystemExit("the native extension vtnative is not built: make native")
    mine = [p for p in human_placements() if p[0] == args.level]
    placements = random.Random(1).sample(mine, min(args.placements, len(mine)))
    n = len(placements)
    level = load(args.level)
    key, payload = level.engine_payload()
    nat = native.NativeLevel(level)
    ref = NodeReference(level)
    engine = Engine()

    def js_node(block):
        return [r["seconds"][0] for r in ref.run([[t, x, y] for _, t, x, y in block])]

    def js_bridge(block):
        out = []
        for _, t, x, y in block:
            t0 = time.perf_counter()
            engine.request("bare", level_key=key, level_dict=payload, jobs=[{"tool": t, "pos": [x, y]}])
            out.append(time.perf_counter() - t0)
        return out

    def run_native(block):
        out = []
        for _, t, x, y in block:
            t0 = time.perf_counter()
            nat.run(t, (x, y))
            out.append(time.perf_counter() - t0)
        return out

    def native_own(block):
        return [nat.time(t, (x, y))[0] for _, t, x, y in block]

    def engine_sim(block):
        out = []
        for _, t, x, y in block:
            t0 = time.perf_counter()
            simulate(level, t, (x, y))
            out.append(time.perf_counter() - t0)
        return out

    workloads = {
        "js node": js_node,
        "js bridge": js_bridge,
        "native": run_native,
        "native own": native_own,
        "engine": engine_sim,
    }
    # Warm up every workload (V8 compiles; the worker loads the level), and compare the bits.
    js = ref.run([[t, x, y] for _, t, x, y in placements])
    identical = sum(bits(nat.run(t, (x, y))) == r["final"] for (_, t, x, y), r in zip(placements, js, strict=True))
    for fn in workloads.values():
        fn(placements[:10])
    times = {k: [[] for _ in placements] for k in workloads}
    order = list(workloads)
    for r in range(args.rounds):
        turn = order[r % len(order) :] + order[: r % len(order)]
        for start in range(0, n, 10):
            block = placements[start : start + 10]
            for k in turn:
                for i, s in enumerate(workloads[k](block)):
                    times[k][start + i].append(s)
    ref.close()
    engine.close()
    per = {k: [statistics.median(t) for t in times[k]] for k in workloads}
    med = {k: median_ms(per[k]) for k in workloads}

    def paired(a, b):
        return statistics.median(x / y for x, y in zip(per[a], per[b], strict=True))

    print(f"{args.level}: {n} human placements, 20 s each (2,200 steps), one core, medians of {args.rounds} rounds")
    print(f"  final states bit-identical, native vs JS core: {identical}/{n}")
    print(f"  load average at the end: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    for k, label in (
        ("js node", "JS core stepping, in node"),
        ("js bridge", "JS core stepping, through the bridge"),
        ("native", "native stepping, from Python"),
        ("native own", "native stepping, inside the extension"),
        ("engine", "engine as used (rules, early stop)"),
    ):
        print(f"  {label:<40} {med[k]:8.3f} ms")
    print("  ratios (medians of the per-placement ratios in parentheses):")
    for a, b in (("native", "js node"), ("native", "js bridge"), ("native own", "js node"), ("native", "engine")):
        print(f"    {a} / {b:<10} {med[a] / med[b]:6.3f}  ({paired(a, b):.3f})   = {med[b] / med[a]:.2f}x faster")


if __name__ == "__main__":
    main()
