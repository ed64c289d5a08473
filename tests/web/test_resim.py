"""Recording is acknowledged at the commit, the re-simulation comes after: group commit (one
transaction for the events that arrive together, a refused one alone), the background worker,
pending placements taken up by the next server, the exports and moving on settling first."""

from __future__ import annotations

import threading

import pytest
from scripted import PRACTICE_SOLUTIONS, FakeClock, Participant, StoreTransport

from virtualtools.web import export
from virtualtools.web.errors import Conflict
from virtualtools.web.store import Store


@pytest.fixture
def store(db_url, quick_experiment):
    s = Store(db_url, quick_experiment, seed=3, clock=FakeClock())
    yield s
    s.close()


def at_practice(store, pid):
    p = Participant(StoreTransport(store), pid)
    p.send("consent", {"agree": True, "version": "1"})
    p.send("instructions_done")
    p.place("obj1", 300.0, 400.0, False, 500)
    p.place("obj2", 100.0, 450.0, False, 900)
    store.clock.advance(0.35)
    assert p.advance()["accepted"]
    return p


def test_events_that_arrive_together_share_one_commit_and_a_refused_one_is_alone(store):
    people = [Participant(StoreTransport(store), f"G{i}") for i in range(4)]
    gate = threading.Event()
    c = store.committer
    blocker = c.submit(lambda db: gate.wait(30))  # holds the writer while the others queue
    futures = [c.submit(store._job(p.sid, p.token, {"seq": 0, "type": "heartbeat"})) for p in people]
    bad = c.submit(store._job(people[0].sid, people[0].token, {"seq": 7, "type": "heartbeat"}))
    futures.append(c.submit(store._job(people[1].sid, people[1].token, {"seq": 1, "type": "heartbeat"})))
    before = c.batches
    gate.set()
    blocker.result(30)
    acks = [f.result(30) for f in futures]
    with pytest.raises(Conflict, match="expected 1"):
        bad.result(30)
    assert [a["seq"] for a in acks] == [0, 0, 0, 0, 1] and c.batches == before + 1
    rows = export.event_rows(store)
    assert sorted((r["session_id"], r["seq"]) for r in rows) == sorted(
        [(p.sid, 0) for p in people] + [(people[1].sid, 1)]
    )


def test_a_placement_is_acknowledged_pending_and_moving_on_settles_it(store):
    p = at_practice(store, "M1")
    tool, x, y = PRACTICE_SOLUTIONS["Practice_1"]
    ack = p.place(tool, x, y, True)
    assert ack["server_outcome"] == "pending" and store.resim.status()["pending"] == 1
    # No worker runs here: the advance re-simulates the level's placement itself, finds the
    # level solved, and lets the participant on before the practice time limit.
    assert p.advance()["accepted"] and p.state()["level"] == "Practice_2"
    assert store.resim.status()["pending"] == 0
    assert store.outcome(p.sid, p.token, ack["seq"]) == {"server_legal": True, "server_success": True, "match": True}


def test_a_false_claim_of_success_does_not_move_the_participant_on(store):
    p = at_practice(store, "M2")
    ack = p.place("obj1", 300.0, 400.0, True)  # the page says solved; the server's core disagrees
    assert p.advance()["accepted"] is False
    assert store.outcome(p.sid, p.token, ack["seq"]) == {"server_legal": True, "server_success": False, "match": False}


def test_the_worker_resimulates_in_the_background(store):
    p = at_practice(store, "W1")
    acks = [p.place("obj1", 300.0 + 5 * i, 400.0, False) for i in range(3)]
    store.resim.start()
    deadline = threading.Event()
    for _ in range(600):
        if store.resim.status()["pending"] == 0:
            break
        deadline.wait(0.05)
    assert store.resim.status()["pending"] == 0 and store.resim.done == 3 + 2
    assert all(store.outcome(p.sid, p.token, a["seq"])["match"] for a in acks)


def test_placements_left_pending_are_taken_up_by_the_next_server(db_url, quick_experiment):
    first = Store(db_url, quick_experiment, seed=3, clock=FakeClock())
    p = at_practice(first, "R1")
    tool, x, y = PRACTICE_SOLUTIONS["Practice_1"]
    p.place(tool, x, y, True)
    assert first.resim.status()["pending"] == 1
    first.close()  # as if killed: nothing re-simulated the placement
    second = Store(db_url, quick_experiment, seed=3)
    try:
        assert second.resim.status()["pending"] == 1
        second.resim.start()
        for _ in range(600):
            if second.resim.status()["pending"] == 0:
                break
            threading.Event().wait(0.05)
        assert second.resim.status()["pending"] == 0
    finally:
        second.close()


def test_the_export_settles_every_pending_placement(store):
    p = at_practice(store, "E1")
    tool, x, y = PRACTICE_SOLUTIONS["Practice_1"]
    p.place(tool, x, y, True)
    assert store.resim.status()["pending"] == 1
    (row,) = export.placement_rows(store, stages=("practice",))
    assert row["server_success"] is True and row["outcomes_match"] is True and row["SuccessTrial"] is True
    assert store.resim.status()["pending"] == 0


def test_data_of_levels_the_experiment_lacks_is_exported_without_a_server_outcome(db_url, quick_experiment, tmp_path):
    import json

    from virtualtools.web.experiment import SUITE, load_experiment

    first = Store(db_url, quick_experiment, seed=3, clock=FakeClock())
    p = Participant(StoreTransport(first), "X1")
    p.through_practice(0.35)
    level = p.state()["level"]
    p.place("obj1", 5.0, 5.0, True)  # left pending: nothing re-simulates it before the close
    first.close()
    cfg = tmp_path / "other.json"
    cfg.write_text(json.dumps({"levels": [str(SUITE / "TallColumn.json")]}))
    other = Store(db_url, load_experiment(cfg))
    try:
        (row,) = export.placement_rows(other)
        assert row["Trial"] == level and row["server_success"] is None and row["outcomes_match"] is None
        assert row["SuccessPlace"] is True  # the page's claim, for want of the server's
        assert other.resim.status()["levels_skipped"] == [level]
    finally:
        other.close()


def test_the_priority_is_lowered_on_the_engine_the_resimulations_use(monkeypatch):
    """Through the engine interface: the node worker's process is reniced; the native core
    (in this process) starts no node worker and is left alone."""
    from virtualtools.web import resim
    from virtualtools.world import bridge

    calls = []
    monkeypatch.setattr(resim.os, "setpriority", lambda *a: calls.append(a))

    class Worker:
        pid = 424242

    class InProcess:
        pass

    def no_worker():
        raise AssertionError("the node worker must not be started for the native core")

    r = resim.Resimulator(store=None)
    r.nice = 10
    monkeypatch.setattr(bridge, "engine", no_worker)
    monkeypatch.setattr(resim.native, "engine", InProcess)
    r._lower_priority()
    assert calls == [] and r._reniced is None
    monkeypatch.setattr(resim.native, "engine", Worker)
    r._lower_priority()
    assert [c[1] for c in calls] == [424242] and r._reniced == 424242
