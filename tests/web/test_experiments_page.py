"""docs/experiments.md as a newcomer follows it: its example config is a valid config, and its\ncommands run, in order."""

from __future__ import annotations

import json
import os
import re
import shlex
import socket
import subprocess
import sys
import time
from pathlib import Path

import httpx
import pytest
from scripted import HttpTransport, Participant

DOC = Path(__file__).resolve().parents[2] / "docs" / "experiments.md"


def test_the_example_config_loads(tmp_path):
    yaml = pytest.importorskip("yaml")
    from virtualtools.web.experiment import SUITE, load_experiment

    block = re.search(r"```yaml\n(.*?)```", DOC.read_text(), re.S).group(1)
    cfg = yaml.safe_load(block)
    assert cfg["design"] == "paper"
    (tmp_path / "levels").symlink_to(SUITE)
    (tmp_path / "my-study.yaml").write_text(block)
    exp = load_experiment(tmp_path / "my-study.yaml")
    assert exp.name == "my-study" and len(exp.main) == len(list(SUITE.glob("*.json")))
    assert exp.config["practice"]["time_limit_s"] == 180


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Served:
    """A `vtools serve` the page's commands started: its address and the admin token it printed."""

    def __init__(self, words, cwd, env):
        self.port = free_port()
        words = [w for w in words]
        words[words.index("--port") + 1] = str(self.port)
        self.url = f"http://127.0.0.1:{self.port}"
        self.proc = subprocess.Popen(words, cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            self._wait_until_up(words)
        except BaseException:
            self.stop()  # a server that never answered is stopped too
            raise

    def _wait_until_up(self, words):
        # It prints the design, a participant link and "admin: http://HOST:PORT/admin?token=TOKEN".
        lines = [self.proc.stdout.readline() for _ in range(3)]
        assert lines[0].startswith("experiment ") and "participant link: http://" in lines[1], lines
        line = lines[2]
        assert "token=" in line, (line, self.proc.stderr.read() if self.proc.poll() is not None else "")
        self.token = line.strip().split("token=", 1)[1]
        for _ in range(600):
            assert self.proc.poll() is None, self.proc.stderr.read()
            try:
                if httpx.get(self.url + "/healthz", timeout=1).status_code == 200:
                    break
            except httpx.HTTPError:
                time.sleep(0.1)
        else:
            raise AssertionError(f"{' '.join(words)} did not answer")

    def play(self, pid: str = "pilot1"):
        """Open the page and play a little, as the pilot step says (consent, a placement)."""
        with httpx.Client(base_url=self.url, timeout=30) as c:
            p = Participant(HttpTransport(c), pid, study="pilot")
            p.send("consent", {"agree": True, "version": "2026-01"})
            p.send("instructions_done")
            assert p.place("obj1", 300.0, 400.0, False)["accepted"]

    def stop(self):
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(15)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        for f in (self.proc.stdout, self.proc.stderr):
            f.close()


def commands():
    """(kind, command) for each line of the page's ```sh and ```text blocks, in order."""
    out = []
    for lang, body in re.findall(r"```(sh|text)\n(.*?)```", DOC.read_text(), re.S):
        for line in body.strip().splitlines():
            out.append((lang, re.sub(r"\s+#.*$", "", line).strip()))
    return out


@pytest.mark.slow
def test_a_newcomer_runs_the_commands_of_the_page(tmp_path, request):
    """Every command of docs/experiments.md, in order, in an empty folder: servers on free
    ports (SQLite, and PostgreSQL where the tests can start one), the addresses opened, the
    export written, a participant deleted; every server stopped at the end."""
    from virtualtools.web.experiment import SUITE

    block = re.search(r"```yaml\n(.*?)```", DOC.read_text(), re.S).group(1)
    (tmp_path / "levels").symlink_to(SUITE)
    (tmp_path / "my-study.yaml").write_text(block)
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    env.pop("VTOOLS_ADMIN_TOKEN", None)
    servers: list[Served] = []
    done: list[str] = []
    try:
        for lang, cmd in commands():
            current = servers[-1] if servers else None
            if lang == "text":
                url = cmd.replace("http://127.0.0.1:8000", current.url).replace("https://your.server", current.url)
                url = url.replace("TOKEN", current.token).replace("{{%", "").replace("%}}", "1")
                r = httpx.get(url, timeout=30)
                assert r.status_code == 200 and "<" in r.text, (cmd, r.status_code, r.text[:300])
                done.append("open")
                continue
            words = shlex.split(cmd)
            if words[:2] == ["make", "setup"]:
                done.append("setup (this checkout is set up)")
            elif words[:2] == ["vtools", "serve"]:
                db = words[words.index("--db") + 1]
                if db.startswith("postgresql://"):
                    try:
                        pg = request.getfixturevalue("postgres")
                    except pytest.skip.Exception:
                        done.append("serve on PostgreSQL skipped (no PostgreSQL here)")
                        continue
                    words[words.index("--db") + 1] = pg.create_database("newcomer")
                servers.append(Served(words, tmp_path, env))
                servers[-1].play()
                done.append("serve")
            elif words[:2] == ["vtools", "export"]:
                r = subprocess.run(words, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
                assert r.returncode == 0, r.stderr
                out = tmp_path / words[words.index("--out") + 1]
                from virtualtools.web.export import PUBLISHED

                assert out.read_text().splitlines()[0].split(",")[: len(PUBLISHED)] == PUBLISHED
                events = (out.parent / "events.csv").read_text()
                assert "consent" in events and "placement" in events
                done.append("export")
            elif words[0] == "curl":
                words = [w.replace("https://your.server", current.url).replace("TOKEN", current.token) for w in words]
                if any("/admin/prolific/" in w for w in words):  # by Prolific ID: a second pilot's
                    current.play("pilot2")
                    words = [
                        re.sub(r"/admin/prolific/[^?]+\?study=STUDY_ID", "/admin/prolific/pilot2?study=pilot", w)
                        for w in words
                    ]
                r = subprocess.run(["curl", "-sS", *words[1:]], capture_output=True, text=True, timeout=60)
                assert r.returncode == 0, r.stderr
                assert json.loads(r.stdout)["events_deleted"] >= 3, r.stdout
                done.append("curl")
            else:
                raise AssertionError(f"docs/experiments.md has a command this test does not know how to run: {cmd}")
            for s in servers:
                assert s.proc.poll() is None, s.proc.stderr.read()
    finally:
        for s in servers:
            s.stop()
    assert done.count("serve") >= 1 and "export" in done and "curl" in done and done.count("open") >= 3, done
