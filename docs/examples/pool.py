"""Many noisy simulations on a process pool (runs as pasted: python docs/examples/pool.py)."""

import virtualtools as vt
from virtualtools.levels import SUITE_DIR


def main() -> None:
    level = vt.load_level(SUITE_DIR / "Nudge_A.json")  # a bundled level
    noise = vt.NoiseModel.paper()  # collision direction 0.2, elasticity 0.2
    actions = [("obj2", (170, 290))] * 100
    outs = vt.simulate_many(level, actions, noise, seeds=0, executor="pool")
    same = vt.simulate_many(level, actions, noise, seeds=0)  # serial: the same outcomes
    assert [o.success for o in outs] == [o.success for o in same]
    print(f"{sum(o.success for o in outs)} of {len(outs)} noisy runs succeed")


# The pool starts its workers with `spawn`, which imports this file again in each of them:
# without this guard every worker would start a pool of its own.
if __name__ == "__main__":
    main()
