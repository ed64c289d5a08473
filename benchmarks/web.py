"""Latency of recording a placement on the experiment server (issue 11): 100 concurrent
clients that follow the page's protocol (sequence numbers, one event in flight each, retries),
each placing tools on its level; a placement's latency includes the server's re-simulation with
the same core and the commit. A real `vtools serve` on 127.0.0.1, SQLite (or --db URL).

    .venv/bin/python benchmarks/web.py [--clients 100] [--placements 5] [--think 0] [--db URL]
                                       [--event placement|heartbeat]

--think S: each client waits a random (exponential, seeded) S seconds on average before each
placement, as a participant does (the paper's: about 4.5 placements in a minute or so); 0 sends
back to back, a stress test well beyond any real study.

Goal: p95 <= 250 ms on the project's 2-core machine.
"""

from __future__ import annotations

import argparse
import json
import random
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path

import httpx

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "web"))
from serverproc import ServerProcess  # noqa: E402

from virtualtools import load_level  # noqa: E402
from virtualtools.web.experiment import SUITE  # noqa: E402

EVENT = "placement"


def client(url: str, i: int, n: int, positions, think: float, lat: list[float], errors: list[str]) -> None:
    rng = random.Random(i)
    with httpx.Client(base_url=url, timeout=30) as c:
        r = c.post("/api/session", json={"PROLIFIC_PID": f"B{i}", "STUDY_ID": "BENCH", "SESSION_ID": "x"}).json()
        sid, tok, seq = r["session_id"], r["token"], r["state"]["next_seq"]
        h = {"X-Session-Token": tok}

        def send(type_, payload):
            nonlocal seq
            ev = {"seq": seq, "type": type_, "payload": payload, "client_ms": 1000}
            for _ in range(20):
                t = time.perf_counter()
                try:
                    resp = c.post(f"/api/session/{sid}/events", json=ev, headers=h)
                except httpx.HTTPError:
                    time.sleep(0.2)
                    continue
                if resp.status_code == 200:
                    seq += 1
                    return time.perf_counter() - t, resp.json()
                errors.append(f"{resp.status_code} {resp.text[:200]}")
                return None, None
            errors.append("gave up")
            return None, None

        send("consent", {"agree": True, "version": "1"})
        send("instructions_done", {})
        for k in range(n):
            if think:
                time.sleep(rng.expovariate(1 / think))
            tool, (x, y) = positions[(i + k) % len(positions)]
            if EVENT == "heartbeat":
                dt, ack = send("heartbeat", {"k": k})
            else:
                payload = {"level": "Playground", "tool": tool, "x": x, "y": y, "legal": True, "success": False}
                dt, ack = send("placement", payload)
            if dt is not None:
                lat.append(dt)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--clients", type=int, default=100)
    ap.add_argument("--placements", type=int, default=5)
    ap.add_argument("--think", type=float, default=0.0)
    ap.add_argument("--db", default=None)
    ap.add_argument(
        "--event", choices=["placement", "heartbeat"], default="placement", help="heartbeat: the store alone"
    )
    args = ap.parse_args()
    global EVENT
    EVENT = args.event
    level = load_level(Path(SUITE).parent.parent / "web" / "experiments" / "Playground.json")
    positions = [(t, (x, y)) for t in level.tools for x in (150, 300, 450) for y in (350, 450, 550)]
    with tempfile.TemporaryDirectory() as d:
        db = args.db or str(Path(d) / "bench.db")
        srv = ServerProcess(db, None).start()
        lat: list[float] = []
        errors: list[str] = []
        try:
            t0 = time.perf_counter()
            threads = [
                threading.Thread(target=client, args=(srv.url, i, args.placements, positions, args.think, lat, errors))
                for i in range(args.clients)
            ]
            for th in threads:
                th.start()
            for th in threads:
                th.join()
            wall = time.perf_counter() - t0
        finally:
            srv.stop()
    lat.sort()
    q = statistics.quantiles(lat, n=100)
    out = {
        "clients": args.clients,
        "think_s": args.think,
        "event": args.event,
        "placements_recorded": len(lat),
        "errors": len(errors),
        "p50_ms": round(q[49] * 1000, 1),
        "p95_ms": round(q[94] * 1000, 1),
        "max_ms": round(lat[-1] * 1000, 1),
        "wall_s": round(wall, 1),
    }
    print(json.dumps(out, indent=1))
    if errors:
        print("first errors:", errors[:3])


if __name__ == "__main__":
    main()
