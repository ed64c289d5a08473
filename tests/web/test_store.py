"""The store on SQLite and on a real PostgreSQL server: the procedure, the event log's
guarantees (ack after commit, replays, gaps, used seqs), codes, resume, deletion, export."""

from __future__ import annotations

import csv
import io
import threading

import pytest
import sqlalchemy as sa
from scripted import FakeClock, Participant, StoreTransport

from virtualtools import engine_version, load_level, simulate
from virtualtools.web import export
from virtualtools.web.experiment import SUITE
from virtualtools.web.store import Store

PUBLISHED_CSV = "data/original_levels/humans/FullGameSuccessData.csv"


@pytest.fixture
def store(db_url, quick_experiment):
    s = Store(db_url, quick_experiment, seed=3, clock=FakeClock())
    yield s
    s.close()


def solution(name):
    meta = load_level(SUITE / f"{name}.json").extra["meta"]
    return meta["solutions"][0], meta["failures"][0]


def test_a_participant_goes_through_the_procedure_and_the_export_has_every_placement(store):
    p = Participant(StoreTransport(store), "P1")
    assert p.state()["stage"] == "consent"
    p.through_practice(0.35)
    st = p.state()
    assert st["stage"] == "main" and st["progress"] == {"main_done": 0, "main_total": 3}
    # The paper's design: one of each pair plus the unpaired level, in a random order.
    levels = []
    for i in range(3):
        name = p.state()["level"]
        levels.append(name)
        good, bad = solution(name)
        ack = p.place(bad["tool"], *bad["position"], False, 2000)
        # Acknowledged once stored; the server's re-simulation comes after the commit.
        assert ack["server_outcome"] == "pending"
        assert store.outcome(p.sid, p.token, ack["seq"]) == {
            "server_legal": True,
            "server_success": False,
            "match": True,
        }
        ack = p.place(good["tool"], *good["position"], True, 4000 + i)
        assert store.outcome(p.sid, p.token, ack["seq"]) == {
            "server_legal": True,
            "server_success": True,
            "match": True,
        }
        assert p.advance()["accepted"]
    assert "CupCart" in levels and len({n.split("_")[0] for n in levels}) == 3
    assert p.state()["stage"] == "debrief"
    p.send("debrief_done")
    status, done = p.t.complete(p.sid, p.token, p.seq)
    assert status == 200 and done["code"] == "C1COMPLETE" and done["status"] == "completed"

    rows = export.placement_rows(store)
    assert [(r["Trial"], r["AttemptNum"], r["SuccessPlace"]) for r in rows] == [
        x for n in levels for x in ((n, 0, False), (n, 1, True))
    ]
    # Numbered as the published data: practice levels 0 and 1, the main levels from 2.
    assert [r["TrialOrder"] for r in rows] == [2, 2, 3, 3, 4, 4]
    for r in rows:
        assert r["ID"] == "Subj_1" and r["SuccessTrial"] is True and r["outcomes_match"] is True
        assert r["engine_version"] == engine_version()
        assert r["level_hash"] == load_level(SUITE / f"{r['Trial']}.json").engine_payload()[0]
        assert (
            r["server_success"]
            == simulate(load_level(SUITE / f"{r['Trial']}.json"), r["Tool"], (r["PosX"], r["PosY"])).success
        )
        assert r["variant"] in ("A", "B", "")
    header = next(csv.reader(io.StringIO(export.placements_csv(store))))
    assert header[:10] == export.PUBLISHED


def test_the_export_starts_with_the_published_columns(tool_games):
    with open(tool_games / PUBLISHED_CSV) as f:
        assert next(csv.reader(f)) == export.PUBLISHED


def test_trial_order_counts_as_the_published_data_does(tool_games, store):
    # In the published data every participant's first main level has TrialOrder 2 (after the
    # two practice levels; the playground is not counted): so does the export's.
    first: dict[str, int] = {}
    with open(tool_games / PUBLISHED_CSV) as f:
        for r in csv.DictReader(f):
            first[r["ID"]] = min(first.get(r["ID"], 99), int(r["TrialOrder"]))
    assert set(first.values()) == {2}
    p = Participant(StoreTransport(store), "TO")
    p.through_practice(0.35)
    good, _ = solution(p.state()["level"])
    p.place(good["tool"], *good["position"], True)
    (row,) = export.placement_rows(store)
    assert row["TrialOrder"] == 2
    assert [r["TrialOrder"] for r in export.placement_rows(store, stages=("practice",))] == [0, 1]


def test_replays_gaps_and_used_sequence_numbers(store):
    t = StoreTransport(store)
    p = Participant(t, "P2")
    first = p.send("consent", {"agree": True, "version": "1"})
    # The same event again: its original acknowledgement, nothing stored twice.
    assert t.event(p.sid, p.token, {"seq": 0, "type": "consent", "payload": {"agree": True, "version": "1"}}) == (
        200,
        first,
    )
    # A different event at a used seq is refused.
    status, body = t.event(p.sid, p.token, {"seq": 0, "type": "consent", "payload": {"agree": False, "version": "1"}})
    assert status == 409 and "already used" in body["detail"]
    # A gap: 409 with the number expected.
    status, body = t.event(p.sid, p.token, {"seq": 5, "type": "heartbeat"})
    assert status == 409 and body["expected"] == 1
    with store.tx() as db:
        assert db.scalar(sa.text("select count(*) from events")) == 1


def test_refusals_name_what_is_wrong(store):
    t = StoreTransport(store)
    p = Participant(t, "P3")
    other = Participant(t, "P4")
    cases = [
        ({"seq": "0", "type": "heartbeat"}, 422, "seq"),
        ({"seq": 0, "type": "nonsense"}, 422, "type"),
        ({"seq": 0, "type": "consent", "payload": {"agree": "yes", "version": "1"}}, 422, "payload.agree"),
        (
            {
                "seq": 0,
                "type": "placement",
                "payload": {"level": "NoSuchLevel", "tool": "obj1", "x": 1, "y": 2, "legal": True},
            },
            404,
            "unknown level",
        ),
    ]
    for ev, want, word in cases:
        status, body = t.event(p.sid, p.token, ev)
        assert status == want and word in body["detail"], (ev, status, body)
    # Out of step with the session (a stale page's click, a stage's event out of its stage): a
    # participant's action, so stored all the same, not applied, and the acknowledgement says why.
    stale = {"level": "Playground", "tool": "obj1", "x": 300, "y": 400, "legal": True}
    status, body = t.event(p.sid, p.token, {"seq": 0, "type": "placement", "payload": stale})
    assert status == 200 and body["stored"] and body["accepted"] is False and body["out_of_step"]
    assert "the session is at level" in body["reason"] or "stage" in body["reason"], body
    status, body = t.event(p.sid, p.token, {"seq": 1, "type": "instructions_done"})
    assert status == 200 and body["accepted"] is False and "consent" in body["reason"]
    assert p.state()["stage"] == "consent" and p.state()["next_seq"] == 2
    # Another participant's session.
    status, body = t.event(p.sid, other.token, {"seq": 0, "type": "heartbeat"})
    assert status == 403 and "token" in body["detail"]
    assert t.event("nosuchsession", p.token, {"seq": 0, "type": "heartbeat"})[0] == 404


def test_a_returning_participant_resumes_their_session(store):
    t = StoreTransport(store)
    p = Participant(t, "P5")
    p.send("consent", {"agree": True, "version": "1"})
    p.send("instructions_done")
    again = Participant(t, "P5")
    assert (again.sid, again.seq) == (p.sid, 2)
    assert again.state()["level"] == "Playground"
    assert Participant(t, "P5", study="S2").sid != p.sid


def test_codes_for_no_consent_withdrawal_and_failed_practice(store):
    t = StoreTransport(store)
    a = Participant(t, "NC")
    a.send("consent", {"agree": False, "version": "1"})
    b = Participant(t, "WD")
    b.send("consent", {"agree": True, "version": "1"})
    # Completion is refused while the page has events the server lacks, and while active.
    assert t.complete(b.sid, b.token, b.seq + 1)[0] == 409
    assert t.complete(b.sid, b.token, b.seq)[0] == 409
    b.send("withdraw")
    c = Participant(t, "SO")
    c.send("consent", {"agree": True, "version": "1"})
    c.send("instructions_done")
    c.place("obj1", 300.0, 400.0, False)
    c.place("obj1", 310.0, 400.0, False)
    t.wait(0.35)
    assert c.advance()["accepted"]
    assert c.advance()["accepted"] is False  # the practice level is neither solved nor timed out
    t.wait(0.99)
    assert c.advance()["accepted"] is False
    t.wait(0.02)
    assert c.advance()["status"] == "screened_out"
    codes = {x.sid: t.complete(x.sid, x.token, x.seq)[1]["code"] for x in (a, b, c)}
    assert [codes[a.sid], codes[b.sid], codes[c.sid]] == ["C0NOCONSENT", "C2WITHDRAWN", "C3SCREENED"]
    # After the end only context events are accepted; others are stored, out of step, unapplied.
    assert b.send("heartbeat")["accepted"]
    status, body = t.event(b.sid, b.token, {"seq": b.seq, "type": "instructions_done"})
    assert status == 200 and body["accepted"] is False and "ended" in body["reason"]


def test_deleting_a_participant_leaves_an_audit_record(store):
    t = StoreTransport(store)
    p = Participant(t, "DEL")
    p.send("consent", {"agree": True, "version": "1"})
    keep = Participant(t, "KEEP")
    keep.send("heartbeat")
    detail = store.delete_participant("Subj_1", "asked by email")
    assert detail["events_deleted"] == 1
    assert [r["pseudonym"] for r in export.session_rows(store)] == ["Subj_2"]
    assert [r["seq"] for r in export.event_rows(store)] == [0]
    (audit,) = export.audit_rows(store)
    assert audit["action"] == "delete_participant" and "Subj_1" in audit["detail"] and "DEL" not in audit["detail"]


def test_concurrent_participants_lose_nothing(store):
    t = StoreTransport(store)
    people = [Participant(t, f"C{i}") for i in range(6)]
    errors = []

    def play(p):
        try:
            p.send("consent", {"agree": True, "version": "1"})
            for i in range(10):
                p.send("heartbeat", {"i": i})
        except Exception as e:  # noqa: BLE001 - reported below
            errors.append(e)

    threads = [threading.Thread(target=play, args=(p,)) for p in people]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert not errors
    by = {}
    for r in export.event_rows(store):
        by.setdefault(r["session_id"], []).append(r["seq"])
    assert all(by[p.sid] == list(range(11)) for p in people)


def test_a_study_that_refuses_resuming_says_so(db_url, tmp_path):
    import json

    from virtualtools.web.experiment import load_experiment

    p = tmp_path / "refuse.json"
    p.write_text(json.dumps({"levels": [str(SUITE / "CupCart.json")], "resume": "refuse"}))
    s = Store(db_url, load_experiment(p))
    try:
        t = StoreTransport(s)
        Participant(t, "R1")
        status, body = t.start("R1")
        assert status == 409 and "resum" in body["detail"]
    finally:
        s.close()


def test_the_migrations_build_exactly_the_models_schema(db_url):
    from alembic.autogenerate import compare_metadata
    from alembic.migration import MigrationContext

    from virtualtools.web.db import migrate, open_engine
    from virtualtools.web.models import Base

    engine = open_engine(db_url)
    try:
        migrate(engine)  # a second run finds nothing to do
        with engine.connect() as conn:
            assert compare_metadata(MigrationContext.configure(conn), Base.metadata) == []
            assert conn.execute(sa.text("select version_num from alembic_version")).scalar() == "0003"
    finally:
        engine.dispose()


def test_two_servers_on_one_database_agree_on_every_session(db_url, quick_experiment):
    # Each server keeps what placements need of a session in memory (store.hot); an event the
    # other server stored meanwhile must make that copy count for nothing.
    a = Store(db_url, quick_experiment, seed=3, clock=FakeClock())
    b = Store(db_url, quick_experiment, seed=4, clock=FakeClock())
    try:
        pa = Participant(StoreTransport(a), "TWO")
        pa.send("consent", {"agree": True, "version": "1"})
        pa.send("instructions_done")
        p = {"level": "Playground", "tool": "obj1", "x": 300.0, "y": 400.0, "legal": True, "success": False}
        pa.send("placement", p, 100)  # seq 2, attempt 0; server a now holds the session in memory
        # The participant's page reaches server b: seq 3 (attempt 1), then a withdrawal (seq 4).
        tb = StoreTransport(b)
        assert tb.event(pa.sid, pa.token, {"seq": 3, "type": "placement", "payload": p, "client_ms": 200})[0] == 200
        assert tb.event(pa.sid, pa.token, {"seq": 4, "type": "withdraw", "payload": {}})[0] == 200
        ta = StoreTransport(a)
        # Server a: seq 3 is used (by a different event), seq 5 is a placement after the end.
        status, body = ta.event(pa.sid, pa.token, {"seq": 3, "type": "heartbeat", "payload": {}})
        assert status == 409 and "already used" in body["detail"] and body["expected"] == 5
        status, body = ta.event(pa.sid, pa.token, {"seq": 5, "type": "placement", "payload": p, "client_ms": 300})
        assert status == 200 and body["accepted"] is False and "ended" in body["reason"]  # stored, not applied
        # A context event is still accepted, and a replay of b's event gets b's acknowledgement.
        assert ta.event(pa.sid, pa.token, {"seq": 6, "type": "heartbeat", "payload": {}})[0] == 200
        status, ack = ta.event(pa.sid, pa.token, {"seq": 3, "type": "placement", "payload": p, "client_ms": 200})
        assert status == 200 and ack["seq"] == 3
        q = "select e.seq, p.attempt from placements p join events e on e.id = p.event_id order by e.seq"
        with a.tx() as db:
            assert [tuple(r) for r in db.execute(sa.text(q))] == [(2, 0), (3, 1)]
    finally:
        a.close()
        b.close()


def test_one_page_at_a_time_and_nothing_lost(store):
    # Two pages of one session (two tabs, or two devices): each opening gives a page id and
    # takes the session over; the older page's events are stored, flagged superseded.
    t = StoreTransport(store)
    st, first = t.start("PG1")
    st2, second = t.start("PG1")
    assert st == st2 == 200 and first["session_id"] == second["session_id"]
    sid, tok, old, new = first["session_id"], first["token"], first["page"], second["page"]
    assert old != new and store.page(sid, tok)["active_page"] == new
    ev = lambda seq, type_, page, **kw: {"seq": seq, "type": type_, "page": page, "payload": kw}  # noqa: E731
    status, ack = t.event(sid, tok, ev(0, "heartbeat", old))
    assert status == 200 and ack["stored"] and ack["superseded"] is True
    status, ack = t.event(sid, tok, ev(1, "consent", new, agree=True, version="1"))
    assert status == 200 and ack["accepted"] and "superseded" not in ack
    # The old page, numbering from what it knew, collides: told where to go on, it sends again.
    status, body = t.event(sid, tok, ev(1, "heartbeat", old))
    assert status == 409 and body["expected"] == 2
    status, ack = t.event(sid, tok, ev(2, "heartbeat", old))
    assert status == 200 and ack["superseded"]
    # Identical events of two pages are two events (their digests differ by page).
    status, ack = t.event(sid, tok, ev(3, "heartbeat", new))
    assert status == 200 and ack["seq"] == 3
    # The code needs every event and placement of the asking page: the new page made 2 events.
    status, _ = t.event(sid, tok, ev(4, "withdraw", new))
    assert status == 200
    status, body = t.complete_page(sid, tok, 5, new, 4, 0)
    assert status == 409 and "the page made 4, the server holds 3" in body["detail"]
    status, body = t.complete_page(sid, tok, 5, new, 3, 0)
    assert status == 200 and body["code"] == "C2WITHDRAWN"
    with store.tx() as db:
        pages = db.execute(sa.text("select page from pages where session_id = :s order by id"), {"s": sid}).scalars()
        assert list(pages) == [old, new]
        by_page = dict(
            db.execute(
                sa.text("select page, count(*) from events where session_id = :s group by page"), {"s": sid}
            ).all()
        )
    assert by_page == {old: 2, new: 3}
