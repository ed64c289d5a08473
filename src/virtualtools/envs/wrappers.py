"""Action wrappers every RL library accepts, over the native ``Dict(tool, position)`` action.

* :class:`NormalizedBoxAction`: ``Box(-1, 1, (3,))``; the first coordinate picks the tool by
  thirds ([-1, -1/3) tool 0, [-1/3, 1/3) tool 1, [1/3, 1] tool 2), the other two are x and y
  scaled from [-1, 1] to the world. A component outside [-1, 1] (or NaN) is refused, not
  clipped: clipping would move it into another tool's third or onto the world's edge.
* :class:`MultiDiscreteAction`: ``MultiDiscrete([3, G, G])``: tool, column, row of a G x G grid
  of cell centres (x = (i + 0.5) * 600 / G; y the same with j, from the bottom).
* :class:`DiscreteAction`: ``Discrete(3 * G * G)``, index = tool * G² + i * G + j (the paper's DQN
  used G = 20).

Each has ``placement(action) -> (tool, (x, y))`` and its inverse ``to_action(tool, (x, y))``
(the nearest grid cell for the discrete ones). An action outside the wrapper's space (a wrong
shape, a number out of range, NaN, a non-integer for the discrete ones, a string) raises
:class:`~virtualtools.errors.PlacementError` naming it.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..errors import PlacementError
from .features import N_TOOLS
from .view import numbers

DEFAULT_GRID = 20


def _dims(env: gym.Env) -> tuple[float, float]:
    space = env.action_space
    if not isinstance(space, spaces.Dict) or "position" not in space.spaces:
        raise PlacementError(f"the action wrappers wrap the native Dict(tool, position) action, got {space}")
    high = space["position"].high
    return float(high[0]), float(high[1])


def _native(tool: int, pos: tuple[float, float]) -> dict[str, Any]:
    return {"tool": int(tool), "position": np.array(pos, dtype=np.float32)}


def _grid(grid: Any) -> int:
    if isinstance(grid, bool) or not isinstance(grid, int | np.integer) or grid < 1:
        raise PlacementError(f"grid must be a positive integer, got {grid!r}")
    return int(grid)


class NormalizedBoxAction(gym.ActionWrapper, gym.utils.RecordConstructorArgs):
    """``Box(-1, 1, (3,), float32)``: (tool by thirds, x, y) in [-1, 1]."""

    def __init__(self, env: gym.Env):
        gym.utils.RecordConstructorArgs.__init__(self)
        gym.ActionWrapper.__init__(self, env)
        self.dims = _dims(env)
        self.action_space = spaces.Box(-1.0, 1.0, (3,), np.float32)

    def placement(self, action: Any) -> tuple[int, tuple[float, float]]:
        """(tool index, (x, y)) of a Box action; PlacementError unless it is 3 numbers in [-1, 1]."""
        a = numbers(action)
        if a is None or a.shape != (3,):
            raise PlacementError(f"action {action!r} is not in Box(-1, 1, (3,)): it is three numbers (tool, x, y)")
        a = a.astype(np.float64)
        if not (np.all(np.isfinite(a)) and np.all(np.abs(a) <= 1.0)):
            raise PlacementError(f"action {action!r} is outside Box(-1, 1, (3,)): each of its numbers is in [-1, 1]")
        tool = min(int(math.floor((a[0] + 1) / 2 * N_TOOLS)), N_TOOLS - 1)
        return tool, (float((a[1] + 1) / 2 * self.dims[0]), float((a[2] + 1) / 2 * self.dims[1]))

    def to_action(self, tool: int, pos: tuple[float, float]) -> np.ndarray:
        t = (tool + 0.5) / N_TOOLS * 2 - 1
        return np.array([t, pos[0] / self.dims[0] * 2 - 1, pos[1] / self.dims[1] * 2 - 1], dtype=np.float32)

    def action(self, action: Any) -> dict[str, Any]:
        return _native(*self.placement(action))


class MultiDiscreteAction(gym.ActionWrapper, gym.utils.RecordConstructorArgs):
    """``MultiDiscrete([3, G, G])``: (tool, column i, row j) of a G x G grid of cell centres."""

    def __init__(self, env: gym.Env, grid: int = DEFAULT_GRID):
        gym.utils.RecordConstructorArgs.__init__(self, grid=grid)
        gym.ActionWrapper.__init__(self, env)
        self.grid, self.dims = _grid(grid), _dims(env)
        self.action_space = spaces.MultiDiscrete([N_TOOLS, self.grid, self.grid])

    def placement(self, action: Any) -> tuple[int, tuple[float, float]]:
        """(tool index, cell centre) of a MultiDiscrete action; PlacementError unless it is 3
        integers (tool, column, row) in range."""
        space = f"MultiDiscrete([3, {self.grid}, {self.grid}])"
        a = numbers(action, "iu")
        if a is None or a.shape != (3,):
            raise PlacementError(f"action {action!r} is not in {space}: it is three integers (tool, column, row)")
        tool, i, j = (int(v) for v in a)
        if not (0 <= tool < N_TOOLS and 0 <= i < self.grid and 0 <= j < self.grid):
            raise PlacementError(f"action {action!r} is outside {space}")
        g = self.grid
        return tool, ((i + 0.5) * self.dims[0] / g, (j + 0.5) * self.dims[1] / g)

    def to_action(self, tool: int, pos: tuple[float, float]) -> np.ndarray:
        g = self.grid
        i = min(max(int(pos[0] / self.dims[0] * g), 0), g - 1)
        j = min(max(int(pos[1] / self.dims[1] * g), 0), g - 1)
        return np.array([tool, i, j], dtype=np.int64)

    def action(self, action: Any) -> dict[str, Any]:
        return _native(*self.placement(action))


class DiscreteAction(gym.ActionWrapper, gym.utils.RecordConstructorArgs):
    """``Discrete(3 * G * G)``: index = tool * G² + i * G + j over the grid of cell centres."""

    def __init__(self, env: gym.Env, grid: int = DEFAULT_GRID):
        gym.utils.RecordConstructorArgs.__init__(self, grid=grid)
        gym.ActionWrapper.__init__(self, env)
        self.grid, self.dims = _grid(grid), _dims(env)
        self.action_space = spaces.Discrete(N_TOOLS * self.grid * self.grid)

    def placement(self, action: Any) -> tuple[int, tuple[float, float]]:
        """(tool index, cell centre) of a Discrete action; PlacementError unless it is an integer in range."""
        a = numbers(action, "iu")
        if a is None or a.shape != () or not 0 <= int(a) < self.action_space.n:
            raise PlacementError(f"action {action!r} is outside Discrete({self.action_space.n})")
        g = self.grid
        tool, rest = divmod(int(a), g * g)
        i, j = divmod(rest, g)
        return tool, ((i + 0.5) * self.dims[0] / g, (j + 0.5) * self.dims[1] / g)

    def to_action(self, tool: int, pos: tuple[float, float]) -> int:
        g = self.grid
        i = min(max(int(pos[0] / self.dims[0] * g), 0), g - 1)
        j = min(max(int(pos[1] / self.dims[1] * g), 0), g - 1)
        return int(tool) * g * g + i * g + j

    def action(self, action: Any) -> dict[str, Any]:
        return _native(*self.placement(action))


WRAPPERS = {"box": NormalizedBoxAction, "multidiscrete": MultiDiscreteAction, "discrete": DiscreteAction}
