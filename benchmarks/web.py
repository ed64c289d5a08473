"""Latency of recording a placement on the experiment server (issue 11): 100 concurrent
clients that follow the page's protocol (sequence numbers, one event in flight each, retries),
each placing tools on its level. A placement's latency is the time to its acknowledgement,
which the server sends once the event is committed (group commit); the re-simulation with the
same core runs after it, in the server's worker, and the benchmark also reports how long the
backlog took to drain. A real `vtools serve` on 127.0.0.1, SQLite (or --db URL). The clients
are asyncio connections, light enough to leave the 2 cores to the server (participants'
browsers run on their own machines).

    .venv/bin/python benchmarks/web.py [--clients 100] [--placements 5] [--think 0] [--db URL]
                                       [--postgres] [--event placement|heartbeat]

--postgres: a throw-away PostgreSQL server (Debian's binaries, as the tests start one) instead
of SQLite; --db URL: a database of your own.

--think S: each client waits a random (exponential, seeded) S seconds on average before each
placement, as a participant does (the paper's: about 4.5 placements in a minute or so); 0 sends
back to back, a stress test well beyond any real study.

Goal: p95 <= 250 ms on the project's 2-core machine.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import random
import statistics
import sys
import tempfile
import time
from pathlib import Path

import httpx

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "web"))
from serverproc import ADMIN, ServerProcess  # noqa: E402

from virtualtools import load_level  # noqa: E402
from virtualtools.web.experiment import SUITE  # noqa: E402

EVENT = "placement"


class Conn:
    """One keep-alive HTTP/1.1 connection (asyncio streams): a load generator light enough that
    100 of them leave the 2 cores to the server, as participants' own machines would."""

    def __init__(self, host: str, port: int):
        self.host, self.port = host, port
        self.r = self.w = None

    async def request(self, method: str, path: str, body=None, headers=None) -> tuple[int, dict]:
        data = json.dumps(body).encode() if body is not None else b""
        head = f"{method} {path} HTTP/1.1\r\nHost: {self.host}\r\nContent-Type: application/json\r\n"
        head += "".join(f"{k}: {v}\r\n" for k, v in (headers or {}).items())
        raw = (head + f"Content-Length: {len(data)}\r\n\r\n").encode() + data
        for attempt in range(2):
            if self.w is None:
                self.r, self.w = await asyncio.open_connection(self.host, self.port)
            self.w.write(raw)
            try:
                status_line = await self.r.readline()
                if not status_line:
                    # The server closed the idle keep-alive connection: open another, as a
                    # browser does, and send again.
                    self.close()
                    if attempt == 0:
                        continue
                    raise ConnectionResetError("the server closed the connection")
                length = 0
                while (line := await self.r.readline()) not in (b"\r\n", b""):
                    k, _, v = line.decode().partition(":")
                    if k.lower() == "content-length":
                        length = int(v)
                payload = await self.r.readexactly(length)
            except (OSError, asyncio.IncompleteReadError):
                self.close()
                raise
            return int(status_line.split()[1]), json.loads(payload or b"null")
        raise AssertionError("unreachable")

    def close(self) -> None:
        if self.w is not None:
            self.w.close()
        self.r = self.w = None


async def client(host, port, i: int, n: int, positions, think: float, lat: list[float], errors: list[str]) -> None:
    """One participant: the page's protocol (one event in flight, sequence numbers, retries)."""
    rng = random.Random(i)
    c = Conn(host, port)
    _, r = await c.request("POST", "/api/session", {"PROLIFIC_PID": f"B{i}", "STUDY_ID": "BENCH", "SESSION_ID": "x"})
    sid, seq, page = r["session_id"], r["state"]["next_seq"], r["page"]
    h = {"X-Session-Token": r["token"]}

    async def send(type_, payload):
        nonlocal seq
        ev = {"seq": seq, "type": type_, "payload": payload, "client_ms": 1000, "page": page}
        for _ in range(20):
            t = time.perf_counter()
            try:
                status, ack = await c.request("POST", f"/api/session/{sid}/events", ev, h)
            except (OSError, asyncio.IncompleteReadError):
                await asyncio.sleep(0.2)
                continue
            if status == 200:
                seq += 1
                return time.perf_counter() - t, ack
            errors.append(f"{status} {ack}"[:200])
            return None, None
        errors.append("gave up")
        return None, None

    await send("consent", {"agree": True, "version": "1"})
    await send("instructions_done", {})
    for k in range(n):
        if think:
            await asyncio.sleep(rng.expovariate(1 / think))
        tool, (x, y) = positions[(i + k) % len(positions)]
        if EVENT == "heartbeat":
            dt, ack = await send("heartbeat", {"k": k})
        else:
            payload = {"level": "Playground", "tool": tool, "x": x, "y": y, "legal": True, "success": False}
            dt, ack = await send("placement", payload)
        if dt is not None:
            lat.append(dt)
    c.close()


async def run_clients(url: str, args, positions, lat, errors) -> None:
    host, port = url.rsplit("//", 1)[1].split(":")
    await asyncio.gather(
        *(client(host, int(port), i, args.placements, positions, args.think, lat, errors) for i in range(args.clients))
    )


def cpu_seconds(pid: int) -> float:
    """User + system CPU seconds of a process so far (Linux /proc; 0 elsewhere)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return 0.0
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def backlog(url: str) -> dict:
    r = httpx.get(url + "/admin/status", headers={"Authorization": f"Bearer {ADMIN}"}, timeout=60)
    return r.json()


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--clients", type=int, default=100)
    ap.add_argument("--placements", type=int, default=5)
    ap.add_argument("--think", type=float, default=0.0)
    ap.add_argument("--db", default=None)
    ap.add_argument("--postgres", action="store_true", help="a throw-away PostgreSQL server (Debian's binaries)")
    ap.add_argument(
        "--event", choices=["placement", "heartbeat"], default="placement", help="heartbeat: the store alone"
    )
    args = ap.parse_args()
    global EVENT
    EVENT = args.event
    level = load_level(Path(SUITE).parent.parent / "web" / "experiments" / "Playground.json")
    positions = [(t, (x, y)) for t in level.tools for x in (150, 300, 450) for y in (350, 450, 550)]
    pg = None
    if args.postgres:
        from pgserver import PostgresServer, find_bin

        bindir = find_bin()
        if bindir is None:
            raise SystemExit("--postgres needs Debian's postgresql (make setup installs it)")
        pg = PostgresServer(bindir)
        pg.start()
        args.db = pg.create_database("bench")
    with tempfile.TemporaryDirectory() as d:
        db = args.db or str(Path(d) / "bench.db")
        srv = ServerProcess(db, None).start()
        lat: list[float] = []
        errors: list[str] = []
        try:
            cpu0 = cpu_seconds(srv.proc.pid)
            t0 = time.perf_counter()
            asyncio.run(run_clients(srv.url, args, positions, lat, errors))
            wall = time.perf_counter() - t0
            cpu = cpu_seconds(srv.proc.pid) - cpu0
            # The re-simulations the acknowledgements did not wait for: how many were left
            # when the last client finished, and how long until none are.
            left = backlog(srv.url)["resimulation"]["pending"]
            while backlog(srv.url)["resimulation"]["pending"]:
                time.sleep(0.2)
            drained = time.perf_counter() - t0
            status = backlog(srv.url)
        finally:
            srv.stop()
            if pg is not None:
                pg.stop()
    lat.sort()
    q = statistics.quantiles(lat, n=100)
    out = {
        "clients": args.clients,
        "think_s": args.think,
        "event": args.event,
        "store": "postgresql" if (args.db or "").startswith("postgres") else "sqlite",
        "placements_recorded": len(lat),
        "errors": len(errors),
        "p50_ms": round(q[49] * 1000, 1),
        "p95_ms": round(q[94] * 1000, 1),
        "max_ms": round(lat[-1] * 1000, 1),
        "wall_s": round(wall, 1),
        # The server process's CPU (not its node workers') per request while the clients ran:
        # with 100 clients back to back, latency ~ 100 x this on a core of its own.
        "server_cpu_ms_per_request": round(cpu / (args.clients * (args.placements + 3)) * 1000, 2),
        "resimulations_pending_at_end": left,
        "all_resimulated_after_s": round(drained, 1),
        "group_commits": status["commits"],
    }
    print(json.dumps(out, indent=1))
    if errors:
        print("first errors:", errors[:3])


if __name__ == "__main__":
    main()
