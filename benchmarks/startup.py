"""Start-up costs a user feels first: ``import virtualtools``, ``import virtualtools.envs``,
loading the frozen setups, constructing an environment, and its first reset and step.

Each import is timed in a fresh interpreter (``--repeat`` times; the median and the range are
printed), so module caches of one run do not help the next. Environment construction is timed
in one process after the imports, for a bundled level (``gym.make`` included) and for a
generated level read from the instance cache.

    .venv/bin/python benchmarks/startup.py [--repeat 5]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time

TIMED = """
import time
t0 = time.perf_counter()
{stmt}
print(time.perf_counter() - t0)
"""

ENV = """
import time
import gymnasium as gym
import virtualtools.envs
t0 = time.perf_counter()
env = gym.make("VirtualTools/{level}-Attempts-v0")
t1 = time.perf_counter()
env2 = gym.make("VirtualTools/{level}-Place-v0")
t2 = time.perf_counter()
obs, info = env.reset(seed=0)
t3 = time.perf_counter()
env.step({{"tool": 0, "position": [300.0, 500.0]}})
t4 = time.perf_counter()
env.step({{"tool": 1, "position": [100.0, 550.0]}})
t5 = time.perf_counter()
print(t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4)
"""


def fresh(code: str) -> list[float]:
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return [float(v) for v in out.stdout.split()]


def line(name: str, samples: list[float]) -> str:
    ms = sorted(s * 1000 for s in samples)
    return f"{name:<44} median {statistics.median(ms):8.1f} ms  (range {ms[0]:.1f}-{ms[-1]:.1f}, n={len(ms)})"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--level", default="Bridge_A")
    args = ap.parse_args()
    stmts = {
        "import virtualtools": "import virtualtools",
        "import virtualtools.envs (gymnasium included)": "import virtualtools.envs",
        "import virtualtools.benchmark + load_setups()": "import virtualtools.benchmark as b; b.load_setups()",
    }
    for name, stmt in stmts.items():
        print(line(name, [fresh(TIMED.format(stmt=stmt))[0] for _ in range(args.repeat)]))
    runs = [fresh(ENV.format(level=args.level)) for _ in range(args.repeat)]
    names = ["gym.make(<Level>-Attempts-v0), first", "gym.make(<Level>-Place-v0), second", "first reset"]
    names += ["first step (starts the engine)", "second step"]
    for i, name in enumerate(names):
        print(line(name, [r[i] for r in runs]))
    t0 = time.perf_counter()
    import gymnasium as gym

    import virtualtools.envs  # noqa: F401

    t1 = time.perf_counter()
    gym.make("VirtualTools/Gen-Basic-Attempts-v1").reset(seed=0)
    t2 = time.perf_counter()
    gym.make("VirtualTools/Gen-Basic-Attempts-v1").reset(seed=0)
    t3 = time.perf_counter()
    print(f"{'(this process) imports':<44} {1000 * (t1 - t0):8.1f} ms")
    print(f"{'Gen-Basic make + reset(seed=0), first':<44} {1000 * (t2 - t1):8.1f} ms (draws or reads the instance)")
    print(f"{'Gen-Basic make + reset(seed=0), again':<44} {1000 * (t3 - t2):8.1f} ms")


if __name__ == "__main__":
    main()
