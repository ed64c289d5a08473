"""Where to place a tool before any thinking (paper S2.1), and the uniform no-prior ablation.

Object-based prior, per draw: a dynamic object uniformly; y from a normal around the object's
centre (sd ``sigma_y``) truncated to the world's height; x from v ~ U(left - sigma_x,
right + sigma_x) over the object's bounding box, replaced by a draw from N(edge, sigma_x) when v
falls outside the box. The tool is uniform (§3.1.1). Only legal placements are kept: draws are
made in batches, checked with ``check_many`` and refused draws drawn again.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.special import ndtr, ndtri

from ..world import Level, check_many
from ..world.objects import Ball, Compound, Container, Poly, Segment, WorldObject
from .base import AgentError

BATCH = 64  # draws per legality request; small requests cost more than they save
MAX_ROUNDS = 200  # batches before a tool is declared unplaceable


def object_bbox(obj: WorldObject) -> tuple[float, float, float, float]:
    """Left, right, bottom, top of an object's initial shape, in world coordinates."""
    if isinstance(obj, Ball):
        (x, y), r = obj.position, obj.radius
        return x - r, x + r, y - r, y + r
    if isinstance(obj, Poly):
        pts = np.asarray(obj.vertices, float)
    elif isinstance(obj, Compound):
        pts = np.concatenate([np.asarray(p, float) for p in obj.polys])
    elif isinstance(obj, Container | Segment):
        pts = np.asarray(obj.points if isinstance(obj, Container) else (obj.p1, obj.p2), float)
        w = obj.width / 2
        return pts[:, 0].min() - w, pts[:, 0].max() + w, pts[:, 1].min() - w, pts[:, 1].max() + w
    else:
        raise AgentError(f"object {obj.name!r} of type {obj.TYPE} has no shape to place tools around")
    return pts[:, 0].min(), pts[:, 0].max(), pts[:, 1].min(), pts[:, 1].max()


def _phi(z: np.ndarray) -> np.ndarray:
    return np.exp(-0.5 * z * z) / math.sqrt(2 * math.pi)


class _Prior:
    """Shared machinery: legal-only sampling in batches from a raw proposal."""

    level: Level

    def _raw(self, n: int, rng: np.random.Generator) -> np.ndarray:
        raise NotImplementedError

    def sample(self, tool: str, n: int, rng: np.random.Generator) -> np.ndarray:
        """``n`` legal positions for ``tool``, shape (n, 2), in the order they were drawn."""
        kept: list[np.ndarray] = []
        have = 0
        for _ in range(MAX_ROUNDS):
            if have >= n:
                break
            pts = self._raw(max(BATCH, 2 * (n - have)), rng)
            legal = np.array([c.legal for c in check_many(self.level, [(tool, (x, y)) for x, y in pts])])
            kept.append(pts[legal])
            have += int(legal.sum())
        else:
            if have < n:
                raise AgentError(
                    f"level {self.level.name!r}: no legal placement of tool {tool!r} found in "
                    f"{MAX_ROUNDS * BATCH} or more draws from the {type(self).__name__}"
                )
        return np.concatenate(kept)[:n]

    def sample_actions(self, n: int, rng: np.random.Generator) -> list[tuple[str, tuple[float, float]]]:
        """``n`` legal (tool, position) actions, the tool uniform over the level's tools (§3.1.1)."""
        tools = self.level.tool_order
        picks = rng.integers(0, len(tools), size=n)
        out: list[tuple[str, tuple[float, float]] | None] = [None] * n
        for t, tool in enumerate(tools):
            idx = np.flatnonzero(picks == t)
            if len(idx):
                for i, (x, y) in zip(idx, self.sample(tool, len(idx), rng)):
                    out[i] = (tool, (float(x), float(y)))
        return out  # type: ignore[return-value]


class ObjectPrior(_Prior):
    """The paper's object-based prior (S2.1) on ``level``."""

    def __init__(self, level: Level, sigma_x: float, sigma_y: float):
        if not (sigma_x > 0 and sigma_y > 0):
            raise AgentError(f"the prior's sigma_x and sigma_y must be positive, got {sigma_x}, {sigma_y}")
        dyn = level.dynamic_objects()
        if not dyn:
            raise AgentError(
                f"level {level.name!r} has no dynamic object: the object-based prior has nothing to "
                "place tools around (use the uniform prior)"
            )
        self.level, self.sigma_x, self.sigma_y = level, float(sigma_x), float(sigma_y)
        self.names = list(dyn)
        self.boxes = np.array([object_bbox(o) for o in dyn.values()])  # left, right, bottom, top
        self.height = float(level.world.dims[1])

    def _raw(self, n: int, rng: np.random.Generator) -> np.ndarray:
        k = rng.integers(0, len(self.boxes), size=n)
        left, right, bottom, top = self.boxes[k].T
        sx = self.sigma_x
        v = rng.uniform(left - sx, right + sx)
        edge = np.where(v < left, left, right)
        x = np.where((v < left) | (v > right), rng.normal(edge, sx), v)
        # y: normal around the centre, truncated to [0, height] by inverting its CDF.
        mu = (bottom + top) / 2
        u = rng.uniform(ndtr(-mu / self.sigma_y), ndtr((self.height - mu) / self.sigma_y))
        y = mu + self.sigma_y * ndtri(np.clip(u, 1e-300, 1 - 1e-16))
        return np.column_stack([x, np.clip(y, 0.0, self.height)])

    def density_x(self, x: np.ndarray, k: int) -> np.ndarray:
        """The x density of draws around object ``k``, before legality (integrates to 1)."""
        left, right = self.boxes[k, :2]
        sx = self.sigma_x
        inside = ((x >= left) & (x <= right)).astype(float)
        tails = _phi((x - left) / sx) + _phi((x - right) / sx)  # sx * N(edge, sx) each
        return (inside + tails) / (right - left + 2 * sx)

    def density_y(self, y: np.ndarray, k: int) -> np.ndarray:
        """The y density of draws around object ``k``, before legality (truncated normal)."""
        mu = (self.boxes[k, 2] + self.boxes[k, 3]) / 2
        s = self.sigma_y
        z = ndtr((self.height - mu) / s) - ndtr(-mu / s)
        inside = (y >= 0) & (y <= self.height)
        return np.where(inside, _phi((y - mu) / s) / (s * z), 0.0)

    def density(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """The joint density of a raw draw (mixture over objects), before legality."""
        return sum(self.density_x(x, k) * self.density_y(y, k) for k in range(len(self.boxes))) / len(self.boxes)


class UniformPrior(_Prior):
    """Every legal placement equally likely (the Simulator + Updating ablation, §3.2)."""

    def __init__(self, level: Level):
        self.level = level
        self.width, self.height = (float(v) for v in level.world.dims)

    def _raw(self, n: int, rng: np.random.Generator) -> np.ndarray:
        return np.column_stack([rng.uniform(0, self.width, n), rng.uniform(0, self.height, n)])

    def density(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """The density of a raw draw, before legality."""
        inside = (x >= 0) & (x <= self.width) & (y >= 0) & (y <= self.height)
        return np.where(inside, 1.0 / (self.width * self.height), 0.0)
