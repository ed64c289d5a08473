"""``vtools reproduce --executor ray --address ...`` on a real two-node Ray cluster, started on
this machine on the loopback address only (``ray.cluster_utils.Cluster``, each node with its own
CPU and a resource of its own): the run files are those of a serial run, byte for byte;
parameter tuning's refit, fanned out as nested tasks, gives the serial file too; both nodes are
stopped and no process of the cluster is left."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from handmade import make_level
from virtualtools.cli import app

ray = pytest.importorskip("ray", reason="the Ray executor needs the [ray] extra")
from ray.cluster_utils import Cluster  # noqa: E402

from virtualtools.experiment.runner import load_levels, run_sweep  # noqa: E402
from virtualtools.world import save_level  # noqa: E402
from virtualtools.world.executors import RayExecutor  # noqa: E402

pytestmark = pytest.mark.slow

TOOL_GAMES = Path(__file__).resolve().parents[2] / ".." / "shared" / "tool-games"
LEVELS = ("Original/Basic.json", "Fork/Towers_A.json")
MODELS = "ssup,prior_sim,prior_update,sim_update,paramtune,guessing"
TINY = {"n_init": 1, "n_sims": 2, "n_iters": 2, "mh_chains": 2, "mh_iterations": 2, "mh_burn_in": 1, "mh_sims": 2}


def ball_on_shelf():
    """tests/agents/scenes.py's scene: knock a ball off a shelf into the goal on the floor."""
    ball = {"type": "Ball", "color": "red", "density": 1, "radius": 15, "position": [300, 285]}
    shelf = {
        "type": "Poly",
        "color": "black",
        "density": 0,
        "vertices": [[250, 250], [250, 270], [350, 270], [350, 250]],
    }
    goal = {"type": "Goal", "color": "green", "vertices": [[420, 1], [420, 40], [598, 40], [598, 1]]}
    return make_level(
        {"Shelf": shelf, "Ball": ball, "Goal": goal},
        {"type": "SpecificInGoal", "goal": "Goal", "obj": "Ball", "duration": 1},
    )


def _args(data: Path, out: Path) -> list[str]:
    args = ["reproduce"]
    for f in LEVELS:
        args += ["--levels", str(data / "levels" / f)]
    humans = data / "data" / "original_levels" / "humans" / "FullGameSuccessData.csv"
    return args + ["--humans", str(humans), "--out", str(out), "--models", MODELS, "--runs", "2"] + [
        "--guessing-step", "40", "--replicates", "20"
    ]  # fmt: skip


def _cluster_processes(marks: list[str]) -> list[str]:
    """Command lines of the processes that name this cluster (its GCS address or session)."""
    found = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit() or int(pid) == os.getpid():
            continue
        try:
            cmd = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        if any(m in cmd for m in marks):
            found.append(f"{pid}: {cmd[:160]}")
    return found


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="the leftover-process check reads /proc")
def test_two_node_cluster_gives_the_serial_files(tmp_path: Path):
    if not TOOL_GAMES.is_dir():
        pytest.skip("needs the published tool-games data at ../shared/tool-games (absent here)")
    data = TOOL_GAMES.resolve()
    serial = tmp_path / "serial"
    r = CliRunner().invoke(app, _args(data, serial))
    assert r.exit_code == 0, r.output

    save_level(ball_on_shelf(), tmp_path / "Shelf.json")
    shelf = load_levels([tmp_path / "Shelf.json"])
    run_sweep("paramtune", shelf, 2, tmp_path / "pt_serial.csv", config=TINY, seed=1, attempts=3)

    cluster = Cluster(
        initialize_head=True,
        head_node_args={"num_cpus": 1, "resources": {"node_a": 1}, "node_ip_address": "127.0.0.1",
                        "include_dashboard": False},
        enable_token_auth=False,
    )  # fmt: skip
    marks = [cluster.address, cluster.head_node.get_session_dir_path()]
    try:
        cluster.add_node(num_cpus=1, resources={"node_b": 1}, node_ip_address="127.0.0.1")
        cluster.wait_for_nodes()
        on_ray = tmp_path / "ray"
        cmd = [sys.executable, "-m", "virtualtools.cli", *_args(data, on_ray), "--executor", "ray"]
        done = subprocess.run([*cmd, "--address", cluster.address], capture_output=True, text=True, timeout=900)
        assert done.returncode == 0, done.stderr[-3000:]
        record = json.loads((on_ray / "reproduce.json").read_text())
        assert record["executor"] == {"kind": "RayExecutor", "workers": 2}  # both nodes' CPUs
        for f in sorted((serial / "runs").glob("*.csv")):
            assert (on_ray / "runs" / f.name).read_bytes() == f.read_bytes(), f.name
        # Parameter tuning's refits as nested tasks on the cluster: the serial file again.
        ex = RayExecutor(address=cluster.address)
        try:
            run_sweep(
                "paramtune", shelf, 2, tmp_path / "pt_ray.csv", config=TINY, seed=1, attempts=3, executor=ex,
                inner="ray",
            )  # fmt: skip
        finally:
            ex.close()
        assert (tmp_path / "pt_ray.csv").read_bytes() == (tmp_path / "pt_serial.csv").read_bytes()
    finally:
        cluster.shutdown()
    deadline = time.monotonic() + 30
    while _cluster_processes(marks) and time.monotonic() < deadline:
        time.sleep(0.5)
    assert _cluster_processes(marks) == []
