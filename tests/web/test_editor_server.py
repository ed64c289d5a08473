"""The editor's server on real files and the real engine: it refuses what it must (names that
leave the folder, bad JSON, invalid levels, a save over a file) with the project's clear 4xx,
writes exactly the text it is given, and runs `vtools check` and SSUP as jobs."""

from __future__ import annotations

import json
import time

import pytest
from fastapi.testclient import TestClient

from virtualtools.experiment.editor_checks import editor_checks
from virtualtools.levels import SUITE_DIR
from virtualtools.web.editor import create_editor_app
from virtualtools.web.errors import NotFound

LEDGE = (SUITE_DIR / "Ledge.json").read_text(encoding="utf-8")


@pytest.fixture
def client(tmp_path):
    (tmp_path / "Ledge.json").write_text(LEDGE, encoding="utf-8")
    with TestClient(create_editor_app(tmp_path, checks=editor_checks())) as c:
        yield c


def test_a_level_is_read_and_saved_byte_for_byte(client, tmp_path):
    assert client.get("/api/folder").json()["levels"] == ["Ledge"]
    assert client.get("/api/levels/Ledge").json()["text"] == LEDGE
    odd = LEDGE.replace("\n", "\r\n")  # any layout is kept as given
    r = client.put("/api/levels/Copy", json={"text": odd})
    assert r.status_code == 200, r.text
    assert (tmp_path / "Copy.json").read_bytes() == odd.encode()


@pytest.mark.parametrize("name", ["../evil", "..", ".hidden", "a..b", "sub%2Fx", "x" * 120, "é"])
def test_names_that_leave_the_folder_are_refused(client, tmp_path, name):
    r = client.put(f"/api/levels/{name}", json={"text": LEDGE})
    assert r.status_code in (404, 422) and "detail" in r.json(), r.text
    assert sorted(p.name for p in tmp_path.parent.iterdir() if p.name.startswith("evil")) == []
    assert sorted(p.name for p in tmp_path.iterdir()) == ["Ledge.json"]


def test_bad_input_is_answered_with_what_is_wrong(client, tmp_path):
    r = client.post("/api/validate", json={"text": "{not json"})
    assert r.status_code == 422 and "not valid JSON (line 1" in r.json()["detail"]
    level = json.loads(LEDGE)
    level["world"]["objects"]["Ball"]["radius"] = -1
    r = client.post("/api/validate", json={"text": json.dumps(level)})
    body = r.json()
    assert r.status_code == 422 and body["field"] == "world.objects.Ball.radius" and body["object"] == "Ball"
    assert client.put("/api/levels/Bad", json={"text": json.dumps(level)}).status_code == 422
    assert not (tmp_path / "Bad.json").exists()
    r = client.put("/api/levels/Ledge", json={"text": LEDGE.replace('"gravity": 200', '"gravity": 100')})
    assert r.status_code == 409 and "overwrite" in r.json()["detail"]
    assert (tmp_path / "Ledge.json").read_text(encoding="utf-8") == LEDGE
    assert client.post("/api/validate", json={"text": 5}).status_code == 422
    assert client.post("/api/review", json={"text": LEDGE, "step": 1}).status_code == 422
    assert client.get("/api/jobs/nope").status_code == 404
    assert client.get("/api/levels/Missing").status_code == 404


def wait(client, job):
    for _ in range(1200):
        s = client.get(f"/api/jobs/{job}").json()
        if s["state"] != "running":
            return s
        time.sleep(0.25)
    raise AssertionError("the job did not finish")


def test_the_check_is_vtools_checks_with_its_grid_for_the_heat_map(client):
    job = client.post("/api/review", json={"text": LEDGE, "step": 60}).json()["job"]
    s = wait(client, job)
    assert s["state"] == "done" and s["done"] == s["total"] == 100 * 3, s
    res = s["result"]
    assert res["grid"] == {"step": 60, "offset": 10} and len(res["points"]) == 100
    for tool, cells in res["heat"].items():
        g = res["guessing"][tool]
        assert cells.count(2) == g["successes"] and 100 - cells.count(0) == g["legal"]


def test_ssup_plays_the_level_on_the_server(client):
    job = client.post("/api/solvability", json={"text": LEDGE, "runs": 1}).json()["job"]
    s = wait(client, job)
    assert s["state"] == "done" and s["done"] == 1, s
    (run,) = s["result"]["runs"]
    assert run["attempts"] >= 1 and run["solved"] == (run["placement"] is not None)


def test_an_editor_on_a_missing_folder_is_refused(tmp_path):
    with pytest.raises(NotFound):
        create_editor_app(tmp_path / "none")


def test_the_admin_links_to_the_editor(quick_experiment, tmp_path):
    from virtualtools.web.server import create_app

    app = create_app(quick_experiment, str(tmp_path / "e.db"), admin_token="t", editor_url="http://127.0.0.1:8123/")
    with TestClient(app) as c:
        page = c.get("/admin?token=t").text
    assert '<a href="http://127.0.0.1:8123/"' in page and "level editor" in page
