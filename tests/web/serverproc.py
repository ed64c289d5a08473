"""A real ``vtools serve`` in a subprocess on 127.0.0.1, for the tests that need one."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import httpx
from pgserver import free_port

ADMIN = "test-admin-token"


class ServerProcess:
    """Start with ``start()``; ``url``; ``kill()`` sends SIGKILL; ``stop()`` ends it politely."""

    def __init__(self, db_url: str, config, port: int | None = None):
        self.db_url = db_url
        self.config = config
        self.port = port or free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self.proc: subprocess.Popen | None = None

    def start(self, timeout: float = 60) -> ServerProcess:
        cmd = [sys.executable, "-m", "virtualtools.web", "serve", "--db", self.db_url, "--port", str(self.port)]
        cmd += ["--host", "127.0.0.1", "--admin-token", ADMIN]
        if self.config is not None:
            cmd += ["--experiment", str(self.config)]
        self.proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=dict(os.environ))
        deadline = time.time() + timeout
        while time.time() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"vtools serve exited: {self.proc.stderr.read().decode()[-2000:]}")
            try:
                if httpx.get(self.url + "/healthz", timeout=1).status_code == 200:
                    return self
            except httpx.HTTPError:
                time.sleep(0.1)
        self.stop()
        raise RuntimeError("vtools serve did not answer in time")

    def kill(self) -> None:
        if self.proc and self.proc.poll() is None:
            self.proc.send_signal(signal.SIGKILL)
            self.proc.wait(10)

    def stop(self) -> None:
        if self.proc and self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.kill()
        if self.proc and self.proc.stderr:
            self.proc.stderr.close()
