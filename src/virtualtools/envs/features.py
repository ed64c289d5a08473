"""The observation: its space and the arrays that fill it.

Keys (shapes for the defaults; every array is a fresh copy at each reset/step):

``image``          (90, 90, 3) uint8   the scene in its initial state (S3.1), row 0 at the top
``tools``          (3, 30, 30, 3) uint8 the three tools in ``Level.tool_order``, each in the game's
                                        90 x 90 px tool box
``objects``        (32, 20) float32     one row per object (file order, then blocks): see FEATURES
``object_mask``    (32,) int8           1 where a row holds an object
``history``        (H, 7) float32       the last H attempts, latest first: tool one-hot (3), x, y
                                        (/ world size), success, distance (the target's minimum
                                        distance to the goal / the no-action one, clipped to 2)
``history_mask``   (H,) int8            1 where a row holds an attempt
``trajectory``     (33, 5) float32      optional: where the last attempt left each object row (and
                                        the placed tool, last row): x, y, sin, cos of the angle,
                                        distance moved / world diagonal
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from gymnasium import spaces

from .. import portable
from ..errors import VirtualToolsError
from ..world.level import PLACED, Level
from ..world.objects import Ball, Block, Compound, Container, Goal, Poly, Segment
from .raster import rgb

OBJECT_TYPES = ("Ball", "Poly", "Segment", "Container", "Compound", "Goal", "Block")
COLOR_CLASSES = ("black", "blue", "red", "green", "grey", "other")
FEATURES = (
    [f"type_{t}" for t in OBJECT_TYPES]
    + ["dynamic", "target", "goal", "x", "y", "width", "height"]
    + [f"color_{c}" for c in COLOR_CLASSES]
)
HISTORY_FEATURES = ("tool_0", "tool_1", "tool_2", "x", "y", "success", "distance")
TRAJECTORY_FEATURES = ("x", "y", "sin", "cos", "moved")
MAX_DISTANCE = 2.0  # the history's normalised distance is clipped here
N_TOOLS = 3


class TooManyObjects(VirtualToolsError, ValueError):
    """The level has more objects than the observation's ``max_objects`` rows."""


def color_class(value: Any, default: str) -> int:
    """The index in COLOR_CLASSES of a level colour: by name, else by its RGB."""
    if isinstance(value, str) and value.lower() in ("gray", "grey"):
        return COLOR_CLASSES.index("grey")
    if isinstance(value, str) and value.lower() in COLOR_CLASSES:
        return COLOR_CLASSES.index(value.lower())
    (r, g, b), _ = rgb(value, default)
    hi, lo = max(r, g, b), min(r, g, b)
    if hi < 60:
        return COLOR_CLASSES.index("black")
    if hi - lo < 40:
        return COLOR_CLASSES.index("grey") if hi < 230 else COLOR_CLASSES.index("other")
    return COLOR_CLASSES.index(("red", "green", "blue")[int(np.argmax([r, g, b]))])


def _points(obj: Any) -> np.ndarray:
    if isinstance(obj, Ball):
        (x, y), r = obj.position, obj.radius
        return np.array([(x - r, y - r), (x + r, y + r)])
    if isinstance(obj, Poly | Goal | Block):
        return np.asarray(obj.vertices, dtype=float)
    if isinstance(obj, Compound):
        return np.asarray([p for poly in obj.polys for p in poly], dtype=float)
    if isinstance(obj, Segment | Container):
        pts = np.asarray([obj.p1, obj.p2] if isinstance(obj, Segment) else obj.points, dtype=float)
        w = obj.width / 2
        return np.concatenate([pts - w, pts + w])
    raise TypeError(f"no geometry for {type(obj).__name__}")


def rows(level: Level) -> list[tuple[str, Any]]:
    """The objects a feature row describes, in order: objects in file order, then blocks."""
    return list(level.objects.items()) + list(level.blocks.items())


def object_features(level: Level, max_objects: int) -> tuple[np.ndarray, np.ndarray]:
    """``(features (max_objects, len(FEATURES)), mask (max_objects,))`` of the initial scene."""
    items = rows(level)
    if len(items) > max_objects:
        raise TooManyObjects(
            f"level {level.name!r} has {len(items)} objects and blocks; the observation holds max_objects={max_objects}"
        )
    W, H = level.world.dims
    gc = level.gcond
    targets = set(gc.targets) if gc else set()
    feats = np.zeros((max_objects, len(FEATURES)), dtype=np.float32)
    mask = np.zeros(max_objects, dtype=np.int8)
    for i, (name, obj) in enumerate(items):
        kind = "Block" if isinstance(obj, Block) else obj.TYPE
        dynamic = not isinstance(obj, Block) and obj.is_dynamic(level.default_density)
        pts = _points(obj)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        f = feats[i]
        f[OBJECT_TYPES.index(kind)] = 1
        f[7] = dynamic
        f[8] = name in targets
        f[9] = gc is not None and name == gc.goal
        f[10:14] = ((lo[0] + hi[0]) / 2 / W, (lo[1] + hi[1]) / 2 / H, (hi[0] - lo[0]) / W, (hi[1] - lo[1]) / H)
        default = "grey" if kind == "Block" else ("green" if kind == "Goal" else ("blue" if dynamic else "black"))
        color = obj.color
        if isinstance(obj, Container) and obj.outer_color is not None:
            color = obj.outer_color
        f[14 + color_class(color, default)] = 1
        mask[i] = 1
    np.clip(feats, 0.0, 1.0, out=feats)
    return feats, mask


def observation_space(
    *, image_size: int, tool_image_size: int, max_objects: int, history: int, trajectory: bool
) -> spaces.Dict:
    """The Dict space of the observation (see the module docstring)."""
    d: dict[str, spaces.Space] = {
        "image": spaces.Box(0, 255, (image_size, image_size, 3), np.uint8),
        "tools": spaces.Box(0, 255, (N_TOOLS, tool_image_size, tool_image_size, 3), np.uint8),
        "objects": spaces.Box(0.0, 1.0, (max_objects, len(FEATURES)), np.float32),
        "object_mask": spaces.MultiBinary(max_objects),
    }
    if history:
        high = np.ones((history, len(HISTORY_FEATURES)), dtype=np.float32)
        high[:, -1] = MAX_DISTANCE
        d["history"] = spaces.Box(np.zeros_like(high), high, dtype=np.float32)
        d["history_mask"] = spaces.MultiBinary(history)
    if trajectory:
        low = np.zeros((max_objects + 1, len(TRAJECTORY_FEATURES)), dtype=np.float32)
        low[:, 2:4] = -1
        d["trajectory"] = spaces.Box(low, np.ones_like(low), dtype=np.float32)
    return spaces.Dict(d)


def history_row(tool: int, pos: tuple[float, float], dims: tuple[float, float], success: bool, distance: float):
    """One history row; ``distance`` is already normalised by the no-action distance."""
    row = np.zeros(len(HISTORY_FEATURES), dtype=np.float32)
    row[tool] = 1
    row[3:5] = np.clip((pos[0] / dims[0], pos[1] / dims[1]), 0, 1)
    row[5] = success
    row[6] = min(max(distance, 0.0), MAX_DISTANCE) if math.isfinite(distance) else MAX_DISTANCE
    return row


def trajectory_rows(
    level: Level,
    max_objects: int,
    initial: dict[str, tuple[float, float]],
    final: dict[str, tuple[float, float, float]] | None,
    placed_start: tuple[float, float] | None,
) -> np.ndarray:
    """Where each row's object ended (static objects where they are) and the placed tool, last row."""
    W, H = level.world.dims
    diag = portable.hypot(W, H)
    out = np.zeros((max_objects + 1, len(TRAJECTORY_FEATURES)), dtype=np.float32)
    final = final or {}

    def fill(row: np.ndarray, start: tuple[float, float], end: tuple[float, float, float]) -> None:
        x, y, a = end
        row[:] = (x / W, y / H, portable.sin(a), portable.cos(a), portable.hypot(x - start[0], y - start[1]) / diag)

    for i, (name, obj) in enumerate(rows(level)):
        start = initial.get(name)
        if start is None:  # static: its bounding-box centre, never moved
            pts = _points(obj)
            start = tuple((pts.min(axis=0) + pts.max(axis=0)) / 2)
        fill(out[i], start, final.get(name, (*start, 0.0)))
    if placed_start is not None and PLACED in final:
        fill(out[-1], placed_start, final[PLACED])
    lo = np.zeros_like(out)
    lo[:, 2:4] = -1
    return np.clip(out, lo, 1.0)
