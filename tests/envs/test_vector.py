"""Vectorised use: Gymnasium's async vector env over subprocesses, and the native batched env
whose step is one simulate_many call."""

from __future__ import annotations

import os
import time

import gymnasium as gym
import numpy as np
import pytest

import virtualtools.envs as vte
import virtualtools.envs.vector as vector
from virtualtools.envs import ToolsPlacementEnv, ToolsPlacementVecEnv
from virtualtools.world import native

SOLVE, FAIL, ILLEGAL = (0, (150.0, 230.0)), (0, (310.0, 550.0)), (0, (10.0, 10.0))  # on Bridge_A


def batch(*placements) -> dict:
    return {
        "tool": np.array([t for t, _ in placements]),
        "position": np.array([p for _, p in placements], dtype=np.float32),
    }


def children(pid: int) -> list[int]:
    out = []
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/stat") as f:
                    if int(f.read().rsplit(")", 1)[1].split()[1]) == pid:
                        out.append(int(d))
            except (OSError, ValueError, IndexError):
                pass
    return out


def gone(pid: int, within: float = 10.0) -> bool:
    end = time.monotonic() + within
    while time.monotonic() < end:
        try:
            with open(f"/proc/{pid}/stat") as f:
                if f.read().rsplit(")", 1)[1].split()[0] == "Z":
                    return True
        except OSError:
            return True
        time.sleep(0.05)
    return False


@pytest.mark.skipif(not os.path.isdir("/proc"), reason="reads child processes from /proc")
@pytest.mark.parametrize("context", ["fork", "spawn"])
def test_async_make_vec_steps_and_shuts_its_subprocesses_down(context):
    envs = gym.make_vec(
        "VirtualTools/Bridge_A-Place-v0", num_envs=2, vectorization_mode="async", vector_kwargs={"context": context}
    )
    obs, _ = envs.reset(seed=0)
    assert obs["image"].shape == (2, 90, 90, 3)
    _, r, term, trunc, info = envs.step(batch(SOLVE, FAIL))
    assert r.tolist() == [1.0, 0.0] and term.tolist() == [True, True] and not trunc.any()
    procs = list(envs.processes)
    workers = [c for p in procs for c in children(p.pid)]  # each subprocess's node engine
    # the native core steps inside each subprocess: no node worker is started
    in_process = native.available() and os.environ.get("VT_ENGINE", "") != "node"
    assert all(p.is_alive() for p in procs) and len(workers) == (0 if in_process else 2)
    envs.close()
    assert not any(p.is_alive() for p in procs)
    assert all(gone(w) for w in workers)


def test_the_batched_env_matches_the_single_env_in_one_simulate_many_call(monkeypatch):
    calls = []
    real = vector.simulate_many
    monkeypatch.setattr(vector, "simulate_many", lambda *a, **k: calls.append(len(a[1])) or real(*a, **k))
    venv = ToolsPlacementVecEnv("Bridge_A", num_envs=3, reward="distance")
    assert venv.single_action_space == ToolsPlacementEnv("Bridge_A").action_space
    venv.reset(seed=0)
    placements = [SOLVE, FAIL, ILLEGAL]
    obs, r, term, trunc, info = venv.step(batch(*placements))
    assert calls == [3]
    for i, (t, p) in enumerate(placements):
        single = ToolsPlacementEnv("Bridge_A", reward="distance")
        single.reset(seed=i)
        o1, r1, t1, u1, i1 = single.step({"tool": t, "position": np.array(p, dtype=np.float32)})
        assert (r[i], term[i], trunc[i]) == (r1, t1, u1)
        if t1 or u1:  # ended: autoreset in the same step, the step's info under final_info
            assert info["_final_obs"][i] and info["final_info"]["legal"][i] == i1["legal"]
            assert all(np.array_equal(info["final_obs"][i][k], o1[k]) for k in o1)
        else:
            assert info["legal"][i] == i1["legal"] == False  # noqa: E712
    assert venv.observation_space.contains(obs)


def test_the_batched_env_truncates_after_illegal_placements_in_a_row():
    venv = ToolsPlacementVecEnv("Bridge_A", num_envs=2, max_illegal=2)
    venv.reset(seed=0)
    assert venv.step(batch(ILLEGAL, FAIL))[3].tolist() == [False, False]
    _, _, term, trunc, _ = venv.step(batch(ILLEGAL, ILLEGAL))
    assert trunc.tolist() == [True, False] and term.tolist() == [False, False]


def test_the_batched_env_is_reproducible_with_noise():
    import virtualtools as vt

    def run() -> list:
        venv = ToolsPlacementVecEnv("Bridge_A", num_envs=2, noise=vt.NoiseModel.paper(), reward="distance")
        venv.reset(seed=5)
        return [venv.step(batch((1, (300.0, 500.0)), (1, (300.0, 500.0))))[1].tolist() for _ in range(2)]

    a = run()
    assert a == run() and a[0][0] != a[0][1]  # same seeds, same rewards; each env its own stream


def test_sync_make_vec_and_the_batched_env_reject_bad_arguments():
    envs = gym.make_vec("VirtualTools/Bridge_A-Attempts-v0", num_envs=2, vectorization_mode="sync")
    assert envs.reset(seed=0)[0]["history"].shape == (2, 10, 7)
    envs.close()
    with pytest.raises(vte.EnvError, match="num_envs"):
        ToolsPlacementVecEnv("Bridge_A", num_envs=0)
    with pytest.raises(vte.EnvError, match="template"):
        ToolsPlacementVecEnv(template="Basic", num_envs=2)


def test_the_batched_env_refuses_unknown_options_bad_actions_and_use_after_close():
    from virtualtools.errors import PlacementError

    venv = ToolsPlacementVecEnv("Bridge_A", num_envs=2)
    with pytest.raises(vte.EnvError, match=r"unknown reset option\(s\) 'level'"):
        venv.reset(seed=0, options={"level": "Ledge"})
    venv.reset(seed=0)
    bad = batch(FAIL, FAIL)
    bad["position"] = np.array([[np.nan, 1.0], [300.0, 300.0]], dtype=np.float32)
    with pytest.raises(PlacementError, match="position"):
        venv.step(bad)
    venv.close()
    with pytest.raises(vte.EnvError, match="the environment is closed"):
        venv.step(batch(FAIL, FAIL))
    with pytest.raises(vte.EnvError, match="the environment is closed"):
        venv.reset(seed=0)


def test_a_sync_vector_env_of_a_template_id_seeds_each_copy_with_its_own_instance():
    envs = gym.make_vec("VirtualTools/Gen-Basic-Attempts-v1", num_envs=2, vectorization_mode="sync", num_levels=3)
    _, infos = envs.reset(seed=4)
    assert list(infos["instance_seed"]) == [1, 2]  # copy i: reset(seed=4 + i), instance (4 + i) % 3
    with pytest.raises(vte.EnvError, match="unknown reset option"):
        envs.reset(options={"level": "Basic_1"})
    envs.close()
