"""What an environment precomputes for a level, and the native action space and its parsing."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from gymnasium import spaces

from .. import portable
from ..errors import PlacementError, VirtualToolsError
from ..world.level import PLACED, Level
from ..world.noise import NoiseModel
from ..world.outcome import Outcome
from ..world.reward import baseline_distance
from ..world.simulate import describe
from . import features as F
from .raster import scene_image, tool_images


class EnvError(VirtualToolsError, RuntimeError):
    """An environment used out of order (step before reset, after the episode ended) or set up
    with an argument it cannot take."""


class LevelView:
    """What an environment precomputes for one level: the static part of the observation, and
    (lazily, one engine request each) the no-action distance and the bodies' initial positions."""

    def __init__(self, level: Level, *, image_size: int, tool_image_size: int, max_objects: int):
        if len(level.tool_order) != F.N_TOOLS:
            raise EnvError(f"level {level.name!r} has {len(level.tool_order)} tools; the environments need 3")
        self.level = level
        self.tools = list(level.tool_order)
        self.image = scene_image(level, image_size)
        self.tool_images = tool_images(level, tool_image_size)
        self.objects, self.object_mask = F.object_features(level, max_objects)
        self.diag = portable.hypot(*level.world.dims)
        self._initial: dict[str, tuple[float, float]] | None = None
        self._offsets: dict[str, tuple[float, float]] = {}

    def baseline(self, noise: NoiseModel | None) -> float:
        """The target's minimum distance to the goal with nothing placed (inf: the tool is the target)."""
        return baseline_distance(self.level, noise)

    def normalised_distance(self, outcome: Outcome, noise: NoiseModel | None) -> float:
        if outcome.success:
            return 0.0
        d0 = self.baseline(noise)
        scale = d0 if math.isfinite(d0) and d0 > 0 else self.diag
        return float(outcome.min_distance) / scale

    def initial_positions(self) -> dict[str, tuple[float, float]]:
        if self._initial is None:
            self._initial = {b["name"]: tuple(b["position"]) for b in describe(self.level) if b["dynamic"]}
        return self._initial

    def placed_start(self, tool: str, pos: tuple[float, float]) -> tuple[float, float]:
        """Where the placed tool's body starts (its centroid, not the placement point)."""
        if tool not in self._offsets:
            body = next(b for b in describe(self.level, tool, (300.0, 300.0)) if b["name"] == PLACED)
            self._offsets[tool] = (body["position"][0] - 300.0, body["position"][1] - 300.0)
        dx, dy = self._offsets[tool]
        return (pos[0] + dx, pos[1] + dy)


def action_space(dims: tuple[float, float] = (600.0, 600.0)) -> spaces.Dict:
    """The native action space."""
    high = np.array(dims, dtype=np.float32)
    return spaces.Dict({"tool": spaces.Discrete(F.N_TOOLS), "position": spaces.Box(0.0, high, (2,), np.float32)})


def parse_action(action: Any) -> tuple[int, tuple[float, float]]:
    """(tool index, (x, y)) from a Dict action (or a (tool, (x, y)) pair)."""
    if isinstance(action, Mapping):
        try:
            tool, pos = action["tool"], action["position"]
        except KeyError as e:
            raise PlacementError(f"an action has keys 'tool' and 'position', missing {e}") from None
    else:
        try:
            tool, pos = action
        except (TypeError, ValueError):
            raise PlacementError(f"an action is {{'tool': i, 'position': (x, y)}}, got {action!r}") from None
    t = np.asarray(tool)
    if t.shape != () or not np.issubdtype(t.dtype, np.integer) or not 0 <= int(t) < F.N_TOOLS:
        raise PlacementError(f"an action's tool is an index in [0, {F.N_TOOLS}), got {tool!r}")
    p = numbers(pos)
    if p is None or p.shape != (2,) or not np.all(np.isfinite(p)):
        raise PlacementError(f"an action's position is two finite numbers (x, y), got {pos!r}")
    return int(t), (float(p[0]), float(p[1]))


def numbers(value: Any, kinds: str = "iuf") -> np.ndarray | None:
    """``value`` as an array of numbers (integer or float dtypes, as ``kinds`` says), or None if
    it is not one: a string, a list holding a string, a ragged list, an object."""
    try:
        a = np.asarray(value)
    except (TypeError, ValueError):
        return None
    return a if a.dtype.kind in kinds else None
