"""A real ``vtools edit`` in a subprocess on 127.0.0.1, and a Chromium page on it."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import httpx
from pgserver import free_port


class EditorProcess:
    """``vtools edit --folder FOLDER``; ``url``; ``stop()`` ends it."""

    def __init__(self, folder: Path, level: str | None = None, cwd: Path | None = None):
        self.folder, self.cwd = folder, cwd
        self.level = level
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self.proc: subprocess.Popen | None = None

    def start(self, timeout: float = 60) -> EditorProcess:
        cmd = [sys.executable, "-m", "virtualtools.cli", "edit", "--folder", str(self.folder)]
        cmd += ["--port", str(self.port), "--no-open"] + ([str(self.folder / self.level)] if self.level else [])
        self.proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, cwd=self.cwd)
        deadline = time.time() + timeout
        while time.time() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"vtools edit exited: {self.proc.stderr.read().decode()[-2000:]}")
            try:
                if httpx.get(self.url + "/healthz", timeout=1).status_code == 200:
                    return self
            except httpx.HTTPError:
                time.sleep(0.1)
        self.stop()
        raise RuntimeError("vtools edit did not answer in time")

    def stop(self) -> None:
        if self.proc and self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(10)
        if self.proc and self.proc.stderr:
            self.proc.stderr.close()


def open_editor(browser, url: str, errors: list[str]):
    """A page on the editor that collects its script errors in ``errors``."""
    page = browser.new_page(viewport={"width": 1600, "height": 1000})
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(url + "/")
    page.wait_for_function("window.vtEditor && Editor.S.doc !== null")
    return page


def world_point(page, x: float, y: float) -> tuple[float, float]:
    """The client pixel of world point (x, y) in the editor's scene."""
    cx, cy = page.evaluate("([x, y]) => Editor.clientPoint(x, y)", [x, y])
    return cx, cy


def click_world(page, x: float, y: float) -> None:
    page.mouse.click(*world_point(page, x, y))


def drag_world(page, a: tuple[float, float], b: tuple[float, float]) -> None:
    page.mouse.move(*world_point(page, *a))
    page.mouse.down()
    page.mouse.move(*world_point(page, (a[0] + b[0]) / 2, (a[1] + b[1]) / 2), steps=3)
    page.mouse.move(*world_point(page, *b), steps=3)
    page.mouse.up()


def settled(page) -> None:
    """Wait for the validator's verdict on the current text."""
    page.wait_for_function("vtEditor.validated()")
