"""The portability workload: fixed computations whose bits must not depend on the CPU, numpy's
SIMD dispatch level, the BLAS kernel, the Python version or the numpy version in the pinned
range (docs/agents.md, "Portable runs"). ``tests/test_portability.py`` runs it in subprocesses
under several dispatch settings and compares what it prints with ``tests/portable_golden.json``.

    python tests/portable_workload.py OUT.json [--paper LEVELS_DIR --paper-out DIR]

prints nothing and writes OUT.json (``--golden FILE``: the golden parts too): ``parts`` (name -> SHA-256 of the part's output), and
``dispatch`` (what numpy, glibc and BLAS chose in this process, to show that a setting really
changed them). With ``--paper``, it also plays SSUP and its three ablations 2 runs on each of
the 20 paper levels (pool) into DIR, for comparison with the committed results/paper files.
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import io
import json
import math
import sys
import tempfile
from pathlib import Path

import numpy as np

BUNDLED = ("Nudge_A", "Bridge_A", "Tower_A")  # levels every agent plays 2 runs on
AGENTS = ("ssup", "prior_sim", "prior_update", "sim_update", "guessing")
TUNE = {"mh_chains": 2, "mh_iterations": 3, "mh_burn_in": 1, "mh_sims": 4}  # a cheap refit
PAPER_AGENTS = ("ssup", "prior_sim", "prior_update", "sim_update")


def digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def floats(values) -> bytes:
    return np.ascontiguousarray(np.asarray(values, dtype="<f8")).tobytes()


def numerics() -> str:
    """portable's functions on seeded inputs over their working ranges."""
    from virtualtools import portable as P

    rng = np.random.default_rng(0)
    x = np.concatenate([rng.uniform(-30, 30, 2000), rng.uniform(-700, 700, 200)])
    pos = np.abs(x) + 1e-3
    p = rng.random(2000)
    parts = [
        P.exp(x),
        P.log(pos),
        P.ndtr(x / 5),
        P.ndtri(p),
        P.powi(p, np.arange(2000) % 40),
        [P.sin(v) for v in x[:300]],
        [P.cos(v) for v in x[:300]],
        [P.atan2(u, v) for u, v in zip(x[:300], x[300:600])],
        [P.hypot(u, v) for u, v in zip(x[:300], x[300:600])],
        [P.seq_sum(x[: k + 1]) for k in range(0, 600, 7)],
    ]
    return digest(b"".join(floats(v) for v in parts))


def reductions() -> str:
    """numpy's own reductions, which the agents keep: their order is the array's, not the CPU's."""
    rng = np.random.default_rng(1)
    scales = np.array([float(f"1e{k}") for k in range(-8, 8)])  # parsed, not np.power (dispatched)
    out = []
    for n in list(range(1, 40)) + [64, 127, 128, 129, 300, 1000]:
        a = rng.normal(size=(3, n)) * scales[rng.integers(0, 16, size=(3, n))]
        out += [a.sum(), a.sum(axis=1), a.mean(axis=0), a.std(axis=1), a.T.sum(axis=0)]
    return digest(b"".join(floats(np.ravel(v)) for v in out))


def _run_file(path: Path) -> bytes:
    """A run file's rows without the Engine column (it names the bundle, not the decisions)."""
    rows = list(csv.reader(io.StringIO(path.read_text())))
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerows(r[:-1] for r in rows)
    return buf.getvalue().encode()


def agents(tmp: Path) -> dict[str, str]:
    from virtualtools.experiment.runner import run_sweep
    from virtualtools.levels import SUITE_DIR
    from virtualtools.world import load_level

    levels = [(n, load_level(SUITE_DIR / f"{n}.json")) for n in BUNDLED]
    out = {}
    for agent in AGENTS:
        f = tmp / f"{agent}.csv"
        run_sweep(agent, levels, 2, f, seed=0)
        out[f"run:{agent}"] = digest(_run_file(f))
    f = tmp / "paramtune.csv"
    run_sweep("paramtune", levels[:1], 1, f, config=TUNE, seed=0)
    out["run:paramtune"] = digest(_run_file(f))
    try:
        import torch  # noqa: F401
    except ImportError:
        return out
    f = tmp / "dqn.csv"
    run_sweep("dqn", levels[:2], 1, f, seed=0)
    out["run:dqn"] = digest(_run_file(f))
    return out


def ranking() -> str:
    """One fold of the cache-ranking baseline, its candidates' outcomes computed afresh."""
    from virtualtools.benchmark.baselines import ranking_log
    from virtualtools.benchmark.setups import load_setups

    log = ranking_log(load_setups(), "within_template", per_tool=4, folds=[0], cache=False)
    return digest(log.to_csv(index=False, float_format=repr).encode())


def env_rollout() -> str:
    """Seeded rollouts of a bundled level's env and a generator's env: every observation array."""
    import gymnasium as gym

    import virtualtools.envs  # noqa: F401

    chunks = []
    for env_id in ("VirtualTools/Nudge_A-Attempts-v0", "VirtualTools/Gen-Basic-Attempts-v1"):
        env = gym.make(env_id)
        env.action_space.seed(0)
        obs, info = env.reset(seed=3)
        for _ in range(4):
            chunks += [np.ascontiguousarray(obs[k]).tobytes() for k in sorted(obs)]
            chunks.append(repr(sorted((k, v) for k, v in info.items() if isinstance(v, int | float | str))).encode())
            obs, r, term, trunc, info = env.step(env.action_space.sample())
            chunks.append(floats([r, term, trunc]))
            if term or trunc:
                obs, info = env.reset(seed=4)
        env.close()
    return digest(b"".join(chunks))


def dispatch() -> dict:
    """What this process's numpy, glibc and BLAS chose, as evidence that a setting changed it."""
    out: dict = {}
    try:
        from numpy.lib.introspect import opt_func_info

        info = opt_func_info(func_name="^(exp|log|sin|power|add)$", signature="float64")
        out["numpy"] = {f: sorted({v["current"] for v in sig.values()}) for f, sig in info.items()}
    except ImportError:  # numpy < 2
        from numpy.core._multiarray_umath import __cpu_features__

        out["numpy"] = sorted(k for k, v in __cpu_features__.items() if v)
    xs = np.random.default_rng(2).uniform(-20, 20, 20000)
    out["glibc_exp"] = digest(floats([math.exp(v) for v in xs]))[:16]
    a = np.random.default_rng(3).normal(size=(64, 64))
    out["blas_dot"] = digest(floats(a @ a))[:16]
    out["python"] = sys.version.split()[0]
    out["numpy_version"] = np.__version__
    return out


def paper(levels_dir: Path, out_dir: Path) -> None:
    from virtualtools.experiment.runner import load_levels, run_sweep
    from virtualtools.world.executors import close_shared

    paths = [levels_dir / "Original", levels_dir / "Fork" / "Towers_A.json", levels_dir / "Fork" / "Towers_B.json"]
    levels = load_levels(paths)
    try:
        for agent in PAPER_AGENTS:
            run_sweep(agent, levels, 2, out_dir / f"{agent}.csv", seed=0, executor="pool")
    finally:
        close_shared()


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("out", type=Path)
    ap.add_argument("--paper", type=Path)
    ap.add_argument("--paper-out", type=Path)
    ap.add_argument("--golden", type=Path, help="also write the parts compared with the golden file there")
    args = ap.parse_args()
    parts = {"numerics": numerics(), "reductions": reductions()}
    with tempfile.TemporaryDirectory() as tmp:
        parts |= agents(Path(tmp))
    parts["ranking"] = ranking()
    parts["env"] = env_rollout()
    if args.paper:
        paper(args.paper, args.paper_out)
    args.out.write_text(json.dumps({"parts": parts, "dispatch": dispatch()}, indent=1, sort_keys=True) + "\n")
    if args.golden:  # the DQN's run is not portable across CPUs (torch's kernels): not golden
        golden = {k: v for k, v in parts.items() if k != "run:dqn"}
        args.golden.write_text(json.dumps({"parts": golden}, indent=1, sort_keys=True) + "\n")


if __name__ == "__main__":
    main()
