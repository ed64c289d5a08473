"""The native port of the JS core (issue #27): chipmunk-js 6.1.1 as the JS core runs it, and
the game's rules on top, in Rust (``native/``, the ``vtnative`` extension), bit for bit.

``NativeLevel(level).run(tool, (x, y))`` steps a placement with no rules and returns every
dynamic body's final state; ``simulate_core`` runs it as the JS core's ``simulate`` does (the
goal, the original clock, the early stop) and answers with the core's result dict. Build the
extension with ``make native`` (or ``pip install ./native``).
"""

from __future__ import annotations

import os
import threading
import time
from collections import OrderedDict
from typing import Any

import numpy as np

from ..errors import EngineError
from . import bridge
from .bridge import MAX_LOADED

try:  # the extension is optional: nothing else in the package needs it
    import vtnative as _vt
except ImportError:  # pragma: no cover - depends on the build
    _vt = None


def available() -> bool:
    return _vt is not None


def _flat(points) -> list[float]:
    return [float(c) for p in points for c in (p[0], p[1])]


def native_spec(payload: dict[str, Any]) -> dict[str, Any]:
    """The JS core's ``prepareLevel`` (level.js) of an engine payload, in the form the
    extension reads; the container geometry is computed natively, as level.js computes it."""
    w = payload["world"]
    defaults = {"density": 1.0, "friction": 0.5, "elasticity": 0.5, **dict(w.get("defaults") or {})}

    def material(o, key):
        v = o.get(key)
        return float(defaults[key] if v is None else v)

    objects = []
    for name, o in (w.get("objects") or {}).items():
        kind = o["type"]
        density = 0.0 if kind == "Goal" else material(o, "density")
        rec = {
            "name": name,
            "type": kind,
            "density": density,
            "dynamic": kind != "Goal" and density != 0,
            "friction": material(o, "friction"),
            "elasticity": material(o, "elasticity"),
            "velocity": (float(o["velocity"][0]), float(o["velocity"][1])) if o.get("velocity") else None,
        }
        if kind in ("Poly", "Goal"):
            rec["verts"] = _flat(o["vertices"])
        elif kind == "Ball":
            rec["position"] = (float(o["position"][0]), float(o["position"][1]))
            rec["radius"] = float(o["radius"])
        elif kind == "Segment":
            rec["p1"] = (float(o["p1"][0]), float(o["p1"][1]))
            rec["p2"] = (float(o["p2"][0]), float(o["p2"][1]))
            rec["radius"] = float(o["width"]) / 2
        elif kind == "Compound":
            rec["polys"] = [_flat(p) for p in o["polys"]]
        elif kind == "Container":
            rec["points"] = [[float(q[0]), float(q[1])] for q in o["points"]]
            rec["radius"] = float(o["width"]) / 2
        else:
            raise ValueError(f"object {name}: unknown type {kind}")
        objects.append(rec)
    gcond = w.get("gcond")
    if gcond:
        gcond = {
            "type": gcond.get("type"),
            "goal": gcond.get("goal"),
            "obj": gcond.get("obj"),
            "objlist": list(gcond.get("objlist") or ()),
            "exclusions": list(gcond.get("exclusions") or ()),
            # goals.js: Number(gcond.duration || 0)
            "duration": float(gcond.get("duration") or 0),
        }
    return {
        "objects": objects,
        "blocks": [_flat(b["vertices"]) for b in (w.get("blocks") or {}).values()],
        "block_names": list((w.get("blocks") or {}).keys()),
        "gcond": gcond or None,
        "tools": {n: [_flat(p) for p in pieces] for n, pieces in (payload.get("tools") or {}).items()},
        "gravity": float(w.get("gravity", 200)),
        "defaults": {k: float(v) for k, v in defaults.items()},
    }


class NativeLevel:
    """A level prepared once for the native stepper."""

    def __init__(self, level) -> None:
        if _vt is None:
            raise RuntimeError("the native extension vtnative is not built (make native)")
        payload = level.engine_payload()[1] if hasattr(level, "engine_payload") else level
        self._lv = _vt.Level(native_spec(payload))

    def run(self, tool: str | None, pos=(0.0, 0.0), max_time: float = 20.0):
        """Final (name, x, y, angle, vx, vy, w) of every dynamic body, in the core's order."""
        return self._lv.run(tool, float(pos[0]), float(pos[1]), max_time)

    def simulate_core(
        self,
        tool: str | None,
        pos=(0.0, 0.0),
        *,
        max_time: float = 20.0,
        stop_early: bool = True,
        path: bool = False,
        final_state: bool = True,
        timeout: float | None = None,
        skip_legality: bool = False,
        rule: str = "chipmunk7",
        noise: dict[str, float] | None = None,
        seed: int = 0,
    ) -> dict[str, Any]:
        """The JS core's ``simulate`` result for one placement (the placement rule first,
        unless ``skip_legality``); ``noise`` is ``NoiseModel.to_core()``, drawn from ``seed``."""
        return self._lv.simulate(
            tool,
            float(pos[0]),
            float(pos[1]),
            max_time,
            stop_early,
            path,
            final_state,
            timeout,
            skip_legality,
            rule,
            noise,
            seed,
        )

    def check(self, tool: str, pos, rule: str = "chipmunk7") -> dict[str, Any]:
        """The JS core's ``checkPlacement``: {legal, reason, object}."""
        return self._lv.check(tool, float(pos[0]), float(pos[1]), rule)

    def trace(self, tool: str | None, pos=(0.0, 0.0), max_time: float = 20.0):
        """The same run's states after every world step."""
        return self._lv.trace(tool, float(pos[0]), float(pos[1]), max_time)

    def time(self, tool: str | None, pos=(0.0, 0.0), max_time: float = 20.0, repeat: int = 1) -> list[float]:
        """Seconds of each of ``repeat`` runs, timed inside the extension."""
        return self._lv.time(tool, float(pos[0]), float(pos[1]), max_time, repeat)


def supports(payload: dict[str, Any]) -> bool:
    """Whether the native core builds this level: every level, once the extension is built
    (segment shapes included)."""
    return _vt is not None


def _what(job: dict[str, Any]) -> str:
    tool = job.get("tool")
    if tool is None:
        return "no action"
    x, y = job["pos"]
    return f"{tool} at ({x:g},{y:g})"


class NativeEngine:
    """The native core behind the node worker's request interface: ``simulate`` and ``legal``
    run in this process (the GIL released while stepping), anything else -- and any level the
    native core cannot build -- goes to the node worker. Errors, timeouts and interrupts keep
    the worker's contract: a failure is an :class:`EngineError` naming the request and the
    placement, a timeout ends the request within 16 world steps, a signal handler's exception
    (KeyboardInterrupt) propagates from the running step, and nothing is left half done."""

    def __init__(self) -> None:
        self._levels: OrderedDict[str, Any] = OrderedDict()
        self._lock = threading.Lock()
        self.info = {"engine": _vt.ENGINE if _vt is not None else None}

    def _level(self, key: str, payload: dict[str, Any]):
        with self._lock:
            lv = self._levels.get(key)
            if lv is None:
                lv = _vt.Level(native_spec(payload))
                if len(self._levels) >= MAX_LOADED:
                    self._levels.popitem(last=False)
                self._levels[key] = lv
            else:
                self._levels.move_to_end(key)
            return lv

    def request(
        self,
        op: str,
        level_key: str | None = None,
        level_dict: dict | None = None,
        *,
        timeout: float | None = None,
        **payload: Any,
    ) -> dict[str, Any]:
        if op not in ("simulate", "legal") or level_dict is None or not supports(level_dict):
            return bridge.engine().request(op, level_key, level_dict, timeout=timeout, **payload)
        jobs = payload["jobs"]
        what = bridge.describe_request({"op": op, "jobs": jobs})
        deadline = None if timeout is None else time.monotonic() + timeout
        lv = self._level(level_key, level_dict)
        if op == "simulate":
            return {"ok": True, "results": self._simulate_batch(lv, jobs, payload, timeout, deadline, what)}
        out = []
        for i, job in enumerate(jobs):
            x, y = job["pos"]
            try:
                out.append(lv.check(job["tool"], float(x), float(y), payload.get("rule") or "chipmunk7"))
            except (ValueError, RuntimeError) as e:
                raise EngineError(f"{what} failed in the native core: placement {i} ({_what(job)}): {e}") from None
        return {"ok": True, "results": out}

    def check_xy(
        self, level_key: str, level_dict: dict, tool: str, xy: np.ndarray, rule: str, *, reasons: bool = False
    ) -> tuple[np.ndarray, list | None, list | None]:
        """The placement rule for ``tool`` at each row of ``xy`` (float64, shape (n, 2)) in one
        call, the GIL released: whether each is legal, and with ``reasons`` each one's reason and
        blocking object (None where legal), as the ``legal`` request gives them."""
        lv = self._level(level_key, level_dict)
        buf = np.ascontiguousarray(xy, dtype=np.float64).tobytes()
        try:
            if reasons:
                legal, why, blocker = lv.check_xy(tool, buf, rule)
            else:
                legal, why, blocker = lv.legal_mask(tool, buf, rule), None, None
        except (ValueError, RuntimeError) as e:
            raise EngineError(f"checking {len(xy)} placements of {tool} failed in the native core: {e}") from None
        return np.frombuffer(legal, dtype=np.uint8).astype(bool), why, blocker

    @staticmethod
    def _simulate_batch(lv, jobs, payload, timeout, deadline, what) -> list[dict[str, Any]]:
        """The whole batch in one call to the extension, the GIL released for all of it (the
        results in the jobs' order, each as ``simulate`` gives it)."""
        o = payload.get("options") or {}
        batch = [
            (job["tool"], float(job["pos"][0]), float(job["pos"][1]), job.get("noise"), int(job.get("seed") or 0))
            for job in jobs
        ]
        try:
            left = None if deadline is None else deadline - time.monotonic()
            if left is not None and left <= 0:
                raise TimeoutError
            return lv.simulate_many(
                batch,
                float(o.get("maxTime", 20.0)),
                bool(o.get("stopEarly", True)),
                bool(o.get("recordPath", False)),
                o.get("finalState", True) is not False,
                left,
                bool(o.get("skipLegality", False)),
                o.get("legality") or "chipmunk7",
            )
        except TimeoutError:
            raise EngineError(f"{what} took longer than the timeout of {timeout:g} s") from None
        except (ValueError, RuntimeError) as e:
            if len(e.args) == 2 and isinstance(e.args[0], int):
                i, msg = e.args
                raise EngineError(
                    f"{what} failed in the native core: placement {i} ({_what(jobs[i])}): {msg}"
                ) from None
            raise EngineError(f"{what} failed in the native core: {e}") from None

    def close(self) -> None:
        with self._lock:
            self._levels.clear()


_native: NativeEngine | None = None
_native_pid: int | None = None
_native_lock = threading.Lock()


def engine():
    """The engine simulations run on: the native core when the extension is built (and
    ``VT_ENGINE`` is not ``node``), else the node worker (:func:`bridge.engine`)."""
    global _native, _native_pid
    choice = os.environ.get("VT_ENGINE", "")
    if choice == "node" or _vt is None:
        if choice == "native":
            raise EngineError("VT_ENGINE=native, but the native extension vtnative is not built (make native)")
        return bridge.engine()
    with _native_lock:
        if _native is None or _native_pid != os.getpid():
            _native = NativeEngine()
            _native_pid = os.getpid()
        return _native
