"""An interrupted, timed-out or failed request never shifts later results, and no JS worker
outlives the Python process it serves."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import pytest

from handmade import cup, make_level
from virtualtools import EngineError, NoiseModel, PlacementError, simulate, simulate_many
from virtualtools.world.bridge import engine
from virtualtools.world.executors import ProcessPool

SRC = Path(__file__).resolve().parents[2] / "src"
# A child Python finds this module, handmade.py and the package.
PATHS = [str(SRC), str(Path(__file__).resolve().parent), str(Path(__file__).resolve().parents[1])]


@pytest.fixture(autouse=True, scope="module")
def node_engine():
    """These tests are about the node worker's (its pid, its retirement, its process): they run on it (VT_ENGINE=node), also where the native
    core is built (tests/world/test_native_engine.py has the native core's own)."""
    old = os.environ.get("VT_ENGINE")
    os.environ["VT_ENGINE"] = "node"
    yield
    if old is None:
        os.environ.pop("VT_ENGINE", None)
    else:
        os.environ["VT_ENGINE"] = old


def level():
    return make_level(
        {
            "Cup": cup(400, 500, 100),
            "Ball": {"type": "Ball", "color": "red", "density": 1, "position": [300, 300], "radius": 15},
        },
        {"type": "SpecificInGoal", "goal": "Cup", "obj": "Ball", "duration": 1},
    )


# Many long runs that never stop early: tens of seconds of work, to be interrupted.
LONG = [("obj1", (100 + i, 500)) for i in range(300)]
PROBES = [("obj1", (290, 400)), ("obj2", (450, 300)), ("obj1", (100, 100))]


def long_batch(executor=None):
    simulate_many(level(), LONG, max_time=600, stop_early=False, executor=executor)


def fresh_answers() -> list[tuple]:
    """What a fresh Python process returns for the probes."""
    code = textwrap.dedent(
        f"""
        import sys; sys.path[:0] = {PATHS!r}
        from test_interrupts import PROBES, level, signature
        from virtualtools import simulate
        print(repr([signature(simulate(level(), t, p, max_time=5)) for t, p in PROBES]))
        """
    )
    return eval(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout)


def signature(o) -> tuple:
    return (o.legal, o.success, o.time, o.min_distance, o.final_state)


@pytest.fixture(scope="module")
def expected():
    return fresh_answers()


def probe(executor=None) -> list[tuple]:
    out = [signature(simulate(level(), t, p, max_time=5)) for t, p in PROBES]
    if executor is not None:
        out2 = [signature(o) for o in simulate_many(level(), PROBES, max_time=5, executor=executor)]
        assert out2 == out
    return out


class Alarm(Exception):
    pass


def interrupt_with_sigalrm(fn):
    def on_alarm(signum, frame):
        raise Alarm

    old = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, 1.0)
    try:
        with pytest.raises(Alarm):
            fn()
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def interrupt_with_keyboard(fn):
    # What Ctrl-C does: SIGINT to the process, which Python turns into KeyboardInterrupt. A test
    # run started in the background (`make test &`) inherits SIGINT ignored, so Python's own
    # handler is put in place for the test, as an interactive session has it.
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(1.0, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            fn()
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, old)


@pytest.mark.slow
@pytest.mark.parametrize("interrupt", [interrupt_with_sigalrm, interrupt_with_keyboard])
def test_an_interrupted_serial_simulation_leaves_later_calls_exact(interrupt, expected):
    probe()  # a worker that has served before
    before = engine().pid
    t0 = time.monotonic()
    interrupt(long_batch)
    assert time.monotonic() - t0 < 5
    assert engine().pid is None  # the interrupted worker was retired
    assert probe() == expected
    assert engine().pid != before


@pytest.mark.slow
@pytest.mark.parametrize("interrupt", [interrupt_with_sigalrm, interrupt_with_keyboard])
def test_an_interrupted_pool_simulation_leaves_later_calls_exact(interrupt, expected):
    pool = ProcessPool(2)
    try:
        probe(pool)
        interrupt(lambda: long_batch(pool))
        assert probe(pool) == expected
    finally:
        pool.close()


def test_a_timeout_raises_engine_error_and_the_engine_stays_usable(expected):
    t0 = time.monotonic()
    with pytest.raises(EngineError, match="timeout of 0.5 s"):
        simulate_many(level(), LONG, max_time=600, stop_early=False, timeout=0.5)
    assert time.monotonic() - t0 < 3
    assert probe() == expected


def test_max_time_is_bounded_and_checked_before_any_work():
    for bad in (1e16, 1e9, 601, 0, -1, float("nan"), float("inf"), "20", True):
        t0 = time.monotonic()
        with pytest.raises(PlacementError, match=r"max_time must be a number of world seconds in \(0, 600\]"):
            simulate(level(), "obj1", (100, 100), max_time=bad)
        assert time.monotonic() - t0 < 1
    assert simulate(level(), "obj1", (100, 100), max_time=600).time == pytest.approx(600, abs=0.11)


def test_a_reply_to_another_request_is_refused_and_the_worker_retired():
    eng = engine()
    eng.request("hello")
    eng._proc.stdin.write(b'{"op": "hello", "id": 1}\n')  # a stray reply now waits in the pipe
    with pytest.raises(EngineError, match="answered request 1"):
        eng.request("hello")
    assert eng.pid is None
    assert eng.request("hello")["ok"]


def test_a_core_error_names_the_operation_and_the_placement():
    eng = engine()
    key, d = level().engine_payload()
    with pytest.raises(EngineError, match=r"'legal' request \(1 placement\) failed .*placement 0 \(objX at \(1,2\)\)"):
        eng.request("legal", level_key=key, level_dict=d, jobs=[{"tool": "objX", "pos": [1, 2]}])
    assert simulate(level(), "obj1", (100, 100)).legal


def descendants(pid: int) -> set[int]:
    children: dict[int, list[int]] = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = Path(f"/proc/{entry}/stat").read_text()
            except OSError:
                continue
            ppid = int(stat[stat.rindex(")") + 2 :].split()[1])
            children.setdefault(ppid, []).append(int(entry))
    out, todo = set(), [pid]
    while todo:
        for c in children.get(todo.pop(), []):
            out.add(c)
            todo.append(c)
    return out


def running(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat[stat.rindex(")") + 2] != "Z"


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads the process table from /proc")
@pytest.mark.parametrize("executor", ["None", "ProcessPool(2)"])
def test_no_worker_outlives_a_python_process_killed_mid_batch(executor):
    code = textwrap.dedent(
        f"""
        import sys; sys.path[:0] = {PATHS!r}
        from test_interrupts import long_batch
        from virtualtools.world.executors import ProcessPool
        if __name__ == "__main__":
            print("go", flush=True)
            long_batch({executor})
        """
    )
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "go"
        deadline = time.monotonic() + 20
        workers: set[int] = set()
        want = 1 if executor == "None" else 2
        while time.monotonic() < deadline:  # wait until every worker is busy with the batch
            workers = {p for p in descendants(proc.pid) if "worker.js" in Path(f"/proc/{p}/cmdline").read_text()}
            if len(workers) >= want:
                break
            time.sleep(0.1)
        assert len(workers) >= want
        time.sleep(0.5)
        everything = descendants(proc.pid)
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=5)
        time.sleep(1.0)
        assert [p for p in everything if running(p)] == []
    finally:
        proc.kill()
        for p in descendants(proc.pid):
            os.kill(p, signal.SIGKILL)


@pytest.mark.parametrize(
    "position", ["12", (1, "2"), (True, 3), (1,), (1, 2, 3), (float("nan"), 1), 5, None, (1 + 2j, 3), b"12"]
)
def test_a_position_is_two_real_numbers(position):
    with pytest.raises(PlacementError, match="position"):
        simulate(level(), "obj1", position)


@pytest.mark.parametrize("seeds", [-1, 2**32, 1.5, True, "3", [1, -2], [0.5, 1], [2**32, 0]])
def test_seeds_are_non_negative_integers_below_2_to_the_32(seeds):
    with pytest.raises(PlacementError, match="seed"):
        simulate_many(level(), [("obj1", (100, 300))] * 2, NoiseModel.paper(), seeds)


def test_numpy_numbers_are_accepted_as_positions_and_seeds():
    import numpy as np

    a = simulate(level(), "obj1", (np.float32(100), np.int64(300)), noise=NoiseModel.paper(), seed=np.uint32(7))
    b = simulate(level(), "obj1", (100.0, 300.0), noise=NoiseModel.paper(), seed=7)
    assert a == b


@pytest.mark.parametrize("value", [float("inf"), float("nan"), -0.1, "0.2", True, None])
def test_noise_parameters_are_finite_and_non_negative(value):
    with pytest.raises(PlacementError, match="collision_direction must be a finite number >= 0"):
        NoiseModel(collision_direction=value)


def test_simulate_is_simulate_many_of_one_placement():
    lv, noise = level(), NoiseModel.paper()
    for tool, pos in PROBES:
        assert simulate(lv, tool, pos) == simulate_many(lv, [(tool, pos)])[0]
        assert simulate(lv, tool, pos, noise=noise, seed=3) == simulate_many(lv, [(tool, pos)], noise, 3)[0]
        assert simulate(lv, tool, pos, noise=noise) == simulate_many(lv, [(tool, pos)], noise)[0]


def test_progress_fires_per_group_of_simulations():
    calls: list[int] = []
    simulate_many(level(), [("obj1", (100 + i % 300, 300)) for i in range(1000)], max_time=0.5, progress=calls.append)
    assert sum(calls) == 1000 and len(calls) >= 4
