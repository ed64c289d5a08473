"""The server through FastAPI's TestClient: the participant API, hostile requests (always a
4xx with a message, never a 5xx), the admin's token, the exports, the command line."""

from __future__ import annotations

import copy
import csv
import io
import json
import random
import time

import pytest
from fastapi.testclient import TestClient
from scripted import HttpTransport, Participant

from virtualtools.web import export
from virtualtools.web.server import MAX_BODY, create_app

ADMIN = "secret-admin"


@pytest.fixture
def client(tmp_path, quick_experiment):
    app = create_app(quick_experiment, str(tmp_path / "e.db"), admin_token=ADMIN, seed=1)
    with TestClient(app, raise_server_exceptions=False) as c:
        yield c


def admin(c, path, **kw):
    return c.get(path, headers={"Authorization": f"Bearer {ADMIN}"}, **kw)


def test_the_page_the_core_and_the_schema_are_served(client):
    assert client.get("/").status_code == 200
    assert "VTCore" in client.get("/vtcore.js").text
    paths = client.get("/openapi.json").json()["paths"]
    assert {"/api/session", "/api/session/{session_id}/events", "/admin/export.csv"} <= set(paths)


def test_hostile_requests_get_a_4xx_with_a_message(client):
    p = Participant(HttpTransport(client), "H1")
    other = Participant(HttpTransport(client), "H2")
    url = f"/api/session/{p.sid}/events"
    tok = {"X-Session-Token": p.token}
    cases = [
        (client.post(url, content=b"{not json", headers={**tok, "Content-Type": "application/json"}), 422),
        (client.post(url, json=[1, 2, 3], headers=tok), 422),
        (client.post(url, json={"seq": 1.5, "type": "heartbeat"}, headers=tok), 422),
        (client.post(url, json={"seq": -1, "type": "heartbeat"}, headers=tok), 422),
        (client.post(url, json={"seq": 0, "type": "heartbeat", "extra": 1}, headers=tok), 422),
        (client.post(url, json={"seq": 0, "type": "heartbeat", "payload": {"x": "a" * 9000}}, headers=tok), 422),
        (client.post(url, content=b"x" * (MAX_BODY + 1), headers=tok), 413),
        (client.post(url, json={"seq": 0, "type": "heartbeat"}), 403),
        (client.post(url, json={"seq": 0, "type": "heartbeat"}, headers={"X-Session-Token": other.token}), 403),
        (client.post("/api/session/nope/events", json={"seq": 0, "type": "heartbeat"}, headers=tok), 404),
        (
            client.post(
                url,
                json={
                    "seq": 0,
                    "type": "placement",
                    "payload": {"level": "Atlantis", "tool": "obj1", "x": 1, "y": 1, "legal": True},
                },
                headers=tok,
            ),
            404,
        ),
        (client.post(url, json={"seq": 3, "type": "heartbeat"}, headers=tok), 409),
        (
            client.post(url, content=b"[" * 30000 + b"]" * 30000, headers={**tok, "Content-Type": "application/json"}),
            400,
        ),
        (client.post(url, content=b'{"seq":0,"type":"heartbeat"}', headers={**tok, "Content-Type": "text/plain"}), 422),
        (
            client.post(
                url,
                content=b'{"seq":99999999999999999999999,"type":"heartbeat"}',
                headers={**tok, "Content-Type": "application/json"},
            ),
            422,
        ),
        (
            client.post(
                url,
                content=b'{"seq":0,"type":"placement","payload":{"level":"Playground","tool":"obj1","x":NaN,"y":1,"legal":true}}',
                headers={**tok, "Content-Type": "application/json"},
            ),
            422,
        ),
        (
            client.post(
                url,
                json={
                    "seq": 0,
                    "type": "placement",
                    "payload": {"level": "Playground", "tool": "hammer", "x": 1, "y": 1, "legal": True},
                },
                headers=tok,
            ),
            404,
        ),
        (client.post("/api/session", json={"PROLIFIC_PID": "a b", "STUDY_ID": "s", "SESSION_ID": "x"}), 422),
        (client.post("/api/session", json={"PROLIFIC_PID": "a"}), 422),
        (client.get(f"/api/session/{p.sid}/state"), 403),
    ]
    for r, want in cases:
        assert r.status_code == want, (r.request.url, r.status_code, r.text)
        assert isinstance(r.json()["detail"], str) and r.json()["detail"]
    assert client.post(url, json={"seq": 3, "type": "heartbeat"}, headers=tok).json()["expected"] == 0


def test_random_garbage_never_gets_a_5xx(client):
    p = Participant(HttpTransport(client), "G1")
    rng = random.Random(11)
    atoms = [None, True, -1, 0, 2**70, 1e308, "", "x" * 50, [], {}, {"level": "Bridge_A"}, "placement", "consent"]
    keys = ["seq", "type", "client_ms", "payload", "level", "tool", "x", "y", "legal", "agree", "version"]

    def value(depth=0):
        if depth < 2 and rng.random() < 0.3:
            return {rng.choice(keys): value(depth + 1) for _ in range(rng.randint(0, 4))}
        return copy.deepcopy(rng.choice(atoms))

    for i in range(150):
        body = value()
        if isinstance(body, dict) and rng.random() < 0.5:
            body["payload"] = {k: value(1) for k in rng.sample(keys, 4)}
        path = rng.choice([f"/api/session/{p.sid}/events", f"/api/session/{p.sid}/complete", "/api/session"])
        r = client.post(
            path, content=json.dumps(body), headers={"X-Session-Token": p.token, "Content-Type": "application/json"}
        )
        assert r.status_code < 500, (i, body, r.text)


def test_admin_needs_the_token_and_exports_the_published_columns(client):
    p = Participant(HttpTransport(client), "A1")
    p.send("consent", {"agree": True, "version": "1"})
    p.send("instructions_done")
    p.place("obj1", 300.0, 400.0, False, 700)
    assert client.get("/api/levels/Nowhere").status_code == 404
    assert client.get("/api/levels/CupCart").json()["world"]["gcond"]["type"]
    assert client.get("/replay").status_code == 200
    paths = (
        "/admin",
        "/admin/export.csv",
        "/admin/events.csv",
        "/admin/sessions.csv",
        "/admin/participants",
        "/admin/placements.json",
    )
    for path in paths:
        assert client.get(path).status_code == 403
        assert client.get(path, params={"token": "wrong"}).status_code == 403
        assert admin(client, path).status_code == 200
    assert "Subj_1" in client.get("/admin", params={"token": ADMIN}).text
    (placed,) = admin(client, "/admin/placements.json").json()
    assert (placed["Trial"], placed["stage"], placed["PosX"]) == ("Playground", "playground", 300.0)
    header = next(csv.reader(io.StringIO(admin(client, "/admin/export.csv").text)))
    assert header == export.PUBLISHED + export.EXTRA
    events = list(csv.DictReader(io.StringIO(admin(client, "/admin/events.csv").text)))
    assert [e["type"] for e in events] == ["consent", "instructions_done", "placement"]
    assert "A1" not in admin(client, "/admin/export.csv").text
    assert client.delete("/admin/participants/Subj_1").status_code == 403
    r = client.delete("/admin/participants/Subj_1", headers={"Authorization": f"Bearer {ADMIN}"})
    assert r.status_code == 200 and r.json()["events_deleted"] == 3
    assert "delete_participant" in admin(client, "/admin/audit.csv").text
    assert list(csv.DictReader(io.StringIO(admin(client, "/admin/events.csv").text))) == []


def test_vtools_export_writes_the_three_files(tmp_path, quick_config, quick_experiment):
    from typer.testing import CliRunner

    from virtualtools.cli import app
    from virtualtools.web.store import Store

    db = str(tmp_path / "e.db")
    s = Store(db, quick_experiment)
    p = Participant(__import__("scripted").StoreTransport(s), "E1")
    p.through_practice(0.35)
    s.close()
    out = tmp_path / "out" / "data.csv"
    r = CliRunner().invoke(app, ["export", "--db", db, "--out", str(out), "--experiment", str(quick_config)])
    assert r.exit_code == 0, r.output
    assert out.read_text().splitlines()[0].split(",")[:10] == export.PUBLISHED
    assert len(list(csv.DictReader(open(tmp_path / "out" / "events.csv")))) == p.seq
    assert list(csv.DictReader(open(tmp_path / "out" / "sessions.csv")))[0]["pseudonym"] == "Subj_1"


def test_vtools_serve_is_a_command():
    from typer.testing import CliRunner

    from virtualtools.cli import app

    r = CliRunner().invoke(app, ["serve", "--help"])
    assert r.exit_code == 0 and "--experiment" in r.output and "--db" in r.output


def test_the_server_resimulates_in_the_background_and_reports_the_backlog(client):
    p = Participant(HttpTransport(client), "BG1")
    p.send("consent", {"agree": True, "version": "1"})
    p.send("instructions_done")
    ack = p.place("obj1", 300.0, 400.0, False)
    assert ack["server_outcome"] == "pending"
    assert client.get("/admin/status").status_code == 403
    for _ in range(600):
        status = admin(client, "/admin/status").json()
        if status["resimulation"]["pending"] == 0:
            break
        time.sleep(0.05)
    assert status["resimulation"]["pending"] == 0 and status["resimulation"]["worker_running"]
    assert status["resimulation"]["placements"] == 1 and status["commits"]["events"] >= 3


def test_texts_are_sanitised_html():
    from virtualtools.web.sanitize import safe_html

    assert safe_html("First.\n\nSecond\nline.") == "<p>First.</p><p>Second<br>line.</p>"
    dirty = (
        '<p onclick="x()">Hi <b>you</b><script>steal()</script><img src=x onerror=y> <a href="javascript:z">a</a></p>'
    )
    clean = safe_html(dirty)
    assert clean.startswith("<p>Hi <b>you</b>") and "steal" not in clean and "onclick" not in clean
    assert "<img" not in clean and "&lt;img" in clean  # shown as text, never a tag
    assert "javascript" not in clean and "<a>a</a>" in clean
    assert safe_html('<a href="https://x.org/a?b=1&c=2">x</a>') == (
        '<a href="https://x.org/a?b=1&amp;c=2" target="_blank" rel="noopener noreferrer">x</a>'
    )
    assert safe_html("<ul><li>one<li>two</ul>").count("</li>") >= 1 and safe_html("<b>open").endswith("</b>")


def test_the_admin_sees_each_participant_and_can_delete_by_prolific_id(client):
    p = Participant(HttpTransport(client), "PROLIFIC5F9A")
    p.send("consent", {"agree": True, "version": "1"})
    p.send("instructions_done")
    level = p.state()["level"]
    # Away from the level for 2 s of its clock, then a placement: the export says so.
    p.send("visibility", {"state": "hidden", "level": level}, 1000)
    p.send("visibility", {"state": "visible", "level": level}, 3000)
    p.place("obj1", 300.0, 400.0, False, 4000)
    page = client.get("/admin/participant/Subj_1", params={"token": ADMIN})
    assert page.status_code == 200 and "PROLIFIC5F9A" in page.text and "Playground" in page.text
    assert "refresh" in page.text and "Subj_1/placements.csv" in page.text
    mine = list(csv.DictReader(io.StringIO(admin(client, "/admin/participant/Subj_1/events.csv").text)))
    assert [e["type"] for e in mine] == ["consent", "instructions_done", "visibility", "visibility", "placement"]
    rows = list(csv.DictReader(io.StringIO(admin(client, "/admin/participant/Subj_1/placements.csv").text)))
    assert rows == []  # the playground is not in the main placements
    (placed,) = [r for r in admin(client, "/admin/placements.json").json() if r["ID"] == "Subj_1"]
    assert placed["hidden_ms"] == 2000
    # The mapping, for the admin only, and never in the data exports.
    mapping = list(csv.DictReader(io.StringIO(admin(client, "/admin/participants.csv").text)))
    assert mapping[0]["pseudonym"] == "Subj_1" and mapping[0]["prolific_pid"] == "PROLIFIC5F9A"
    for data in ("/admin/export.csv", "/admin/events.csv", "/admin/sessions.csv"):
        assert "PROLIFIC5F9A" not in admin(client, data).text
    assert client.get("/admin/participant/Nobody", params={"token": ADMIN}).status_code == 404
    assert client.delete("/admin/prolific/PROLIFIC5F9A").status_code == 403
    r = client.delete("/admin/prolific/NOPE", headers={"Authorization": f"Bearer {ADMIN}"})
    assert r.status_code == 404 and "NOPE" in r.json()["detail"]
    r = client.delete("/admin/prolific/PROLIFIC5F9A", headers={"Authorization": f"Bearer {ADMIN}"})
    assert r.status_code == 200 and r.json()["events_deleted"] == 5 and r.json()["pseudonym"] == "Subj_1"
    assert list(csv.DictReader(io.StringIO(admin(client, "/admin/participants.csv").text))) == []


def test_with_prolific_ids_hidden_nobody_sees_the_mapping(tmp_path, quick_config):
    from virtualtools.web.experiment import load_experiment

    cfg = json.loads(quick_config.read_text()) | {"data_protection": {"prolific_ids": "none"}}
    cfg["levels"] = [str(p) for p in cfg["levels"]]
    (tmp_path / "c.json").write_text(json.dumps(cfg))
    app = create_app(load_experiment(tmp_path / "c.json"), str(tmp_path / "e.db"), admin_token=ADMIN, seed=1)
    with TestClient(app, raise_server_exceptions=False) as c:
        Participant(HttpTransport(c), "HIDDENPID").send("consent", {"agree": True, "version": "1"})
        assert "HIDDENPID" not in c.get("/admin", params={"token": ADMIN}).text
        assert "HIDDENPID" not in c.get("/admin/participant/Subj_1", params={"token": ADMIN}).text
        r = admin(c, "/admin/participants.csv")
        assert r.status_code == 403 and "none" in r.json()["detail"]
        r = c.delete("/admin/prolific/HIDDENPID", headers={"Authorization": f"Bearer {ADMIN}"})
        assert r.status_code == 200  # deletion by Prolific ID still works


def test_vtools_serve_says_in_one_line_that_the_port_is_in_use(tmp_path):
    import socket
    import subprocess
    import sys

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        cmd = [sys.executable, "-m", "virtualtools.cli", "serve", "--db", str(tmp_path / "x.db"), "--port", str(port)]
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert r.returncode == 1 and r.stdout == "", (r.stdout, r.stderr)
    assert r.stderr.strip().splitlines() == [r.stderr.strip()] and "cannot listen on 127.0.0.1" in r.stderr
    assert "Traceback" not in r.stderr and not (tmp_path / "x.db").exists()
