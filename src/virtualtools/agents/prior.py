"""Where to place a tool before any thinking (paper S2.1), and the uniform no-prior ablation.

Object-based prior, per draw: a dynamic object uniformly; y from a normal around the object's
centre (sd ``sigma_y``) truncated to the world's height; x from v ~ U(left - sigma_x,
right + sigma_x) over the object's bounding box, replaced by a draw from N(edge, sigma_x) when v
falls outside the box. The tool is uniform (§3.1.1).

"Truncated on each side by the legal lowest and highest positions" (S2.1) is read as the
published runs show it. The y is clipped, not renormalised, to the tool's lowest and highest
positions in the world (GAP px above the world's bottom, below its top). A draw that then
overlaps a dynamic object is not drawn again but moved, at the same x, down to the highest legal
y below it, GAP px under that object. Any other illegal draw (overlapping a static object, in a
no-placement region or a goal area, or with nothing legal below, or one that would be moved
through a no-placement region) is drawn again. The published Prior + Simulator runs put 189 of
their 466 Bridge placements of obj1 at exactly y = 48 (its half-height 45 + 3: on the floor),
54 at y = 62 (3 px under the dynamic plank) and 12 at y = 387 (3 px under the ball); Table_A's
obj1 at 48 and 57 (under the dynamic table), obj3 at 23 and 82; Prevention's at 357 (under the
Blocker). There is no such mass under a static object (Unsupport's MidTable) or a no-placement
region, nor on top of any object, nor in the uniform-prior ablation's runs.

The uniform prior keeps legal draws only. Draws are made in batches and checked with
``check_many``. The normal CDF and its inverse are :mod:`virtualtools.portable`'s (cephes, as
scipy computes them, on exp and log that do not depend on the CPU).
"""

from __future__ import annotations

from collections import OrderedDict
from functools import lru_cache

import numpy as np

from ..portable import exp, ndtr, ndtri
from ..world import IllegalReason, Level, check_positions
from ..world.objects import Ball, Compound, Container, Poly, Segment, WorldObject
from .base import AgentError

BATCH = 64  # draws per legality request; small requests cost more than they save
MAX_ROUNDS = 200  # batches before a tool is declared unplaceable
GAP = 3.0  # px between a clipped or moved draw and the floor or what it is under (module docstring)
COLUMN_STEP = 2.0  # px between the y values a column is checked at
BISECT_STEPS = 10  # refinements of a legal boundary at a draw's own x
# (level hash, tool) -> x -> legal ys, least recently used first. It must hold every level of a
# sweep: the runner plays run i of every level before run i + 1, so a cache smaller than the
# sweep can be emptied of a level before that level's next run (it held 16 levels, docs/agents.md
# "Speed").
_COLUMNS: OrderedDict[tuple[str, str], dict[int, np.ndarray]] = OrderedDict()
_COLUMN_LEVELS = 128  # levels whose columns are kept in this process (at most ~2 MB each)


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
    return exp(-0.5 * z * z) / 2.5066282746310002  # sqrt(2 pi)


@lru_cache(maxsize=1024)
def _cdf_bounds(mu: tuple[float, ...], sigma_y: float, height: float) -> tuple[np.ndarray, np.ndarray]:
    """ndtr at the world's bottom and top of each object's y normal (cached: every run of a
    level builds its prior again)."""
    m = np.array(mu)
    lo, hi = ndtr(-m / sigma_y), ndtr((height - m) / sigma_y)
    lo.flags.writeable = hi.flags.writeable = False
    return lo, hi


class _Prior:
    """Shared machinery: legal-only sampling in batches from a raw proposal."""

    level: Level

    def _raw(self, n: int, rng: np.random.Generator) -> np.ndarray:
        raise NotImplementedError

    def _legal(self, tool: str, pts: np.ndarray) -> np.ndarray:
        return check_positions(self.level, tool, pts)[0]

    def _legalise(self, tool: str, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The draws to keep (possibly moved) and which of them are usable: here, legal ones."""
        return pts, self._legal(tool, pts)

    def sample(self, tool: str, n: int, rng: np.random.Generator) -> np.ndarray:
        """``n`` legal positions for ``tool``, shape (n, 2), in the order they were drawn."""
        kept: list[np.ndarray] = []
        have = 0
        for _ in range(MAX_ROUNDS):
            if have >= n:
                break
            pts, legal = self._legalise(tool, self._raw(max(BATCH, 2 * (n - have)), rng))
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
        self.width, self.height = (float(v) for v in level.world.dims)
        # The CDF of each object's y normal at the world's bottom and top (the truncation).
        mu = (self.boxes[:, 2] + self.boxes[:, 3]) / 2
        self._cdf_bounds = _cdf_bounds(tuple(mu.tolist()), self.sigma_y, self.height)

    def _raw(self, n: int, rng: np.random.Generator) -> np.ndarray:
        k = rng.integers(0, len(self.boxes), size=n)
        left, right, bottom, top = self.boxes[k].T
        sx = self.sigma_x
        v = rng.uniform(left - sx, right + sx)
        edge = np.where(v < left, left, right)
        x = np.where((v < left) | (v > right), rng.normal(edge, sx), v)
        # y: normal around the centre, truncated to [0, height] by inverting its CDF.
        mu = (bottom + top) / 2
        u = rng.uniform(self._cdf_bounds[0][k], self._cdf_bounds[1][k])
        y = mu + self.sigma_y * ndtri(np.clip(u, 1e-300, 1 - 1e-16))
        return np.column_stack([x, np.clip(y, 0.0, self.height)])

    def _legalise(self, tool: str, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Clip each draw's y to the tool's lowest and highest positions in the world, then move an
        illegal one down under what it overlaps; one with nothing legal below is dropped."""
        pts = pts.copy()
        pts[:, 1] = np.clip(pts[:, 1], *self._y_range(tool))
        legal, why, blocker = check_positions(self.level, tool, pts, reasons=True)
        # Only a draw that overlaps a dynamic object is moved; one that overlaps a static object,
        # a no-placement region or a goal area is drawn again (module docstring).
        dynamic = set(self.names)
        bad = np.flatnonzero([w is IllegalReason.OVERLAP and b in dynamic for w, b in zip(why, blocker)])
        if not len(bad):
            return pts, legal
        x, y = pts[bad, 0], pts[bad, 1]
        # The highest legal y below the draw on the tool's 1-px column at the nearest whole x ...
        near = np.full(len(bad), np.nan)
        for i, (xi, yi) in enumerate(zip(x, y)):
            col = self._column(tool, round(xi)) if 0 <= xi <= self.width else np.empty(0)
            below = col[col < yi]
            if len(below):
                near[i] = below[-1]
        has = np.isfinite(near)
        # A draw is not moved into, out of or through a no-placement region.
        has[has] = ~self._sweeps_block(tool, x[has], near[has], y[has])
        has[has] = self._legal(tool, np.column_stack([x[has], near[has]]))  # ... legal at x itself
        idx, x, lo, hi = bad[has], x[has], near[has], y[has]
        # ... then the boundary between it (legal) and the draw (illegal), by bisection.
        for _ in range(BISECT_STEPS):
            mid = (lo + hi) / 2
            ok = self._legal(tool, np.column_stack([x, mid]))
            lo, hi = np.where(ok, mid, lo), np.where(ok, hi, mid)
        under = lo - GAP
        ok = self._legal(tool, np.column_stack([x, under]))
        pts[idx, 1] = np.where(ok, under, lo)
        legal[idx] = True
        return pts, legal

    def _sweeps_block(self, tool: str, x: np.ndarray, y0: np.ndarray, y1: np.ndarray) -> np.ndarray:
        """Whether the tool's bounding box, swept at x from y0 up to y1, meets a block's box."""
        pts = np.concatenate([np.asarray(p, float) for p in self.level.tools[tool]])
        (tx0, ty0), (tx1, ty1) = pts.min(axis=0), pts.max(axis=0)
        hit = np.zeros(len(x), bool)
        for block in self.level.blocks.values():
            v = np.asarray(block.vertices, float)
            (bx0, by0), (bx1, by1) = v.min(axis=0), v.max(axis=0)
            hit |= (x + tx1 > bx0) & (x + tx0 < bx1) & (y1 + ty1 > by0) & (y0 + ty0 < by1)
        return hit

    def _y_range(self, tool: str) -> tuple[float, float]:
        """The tool's lowest and highest placement y in the world, GAP px from its bottom and top."""
        pts = np.concatenate([np.asarray(p, float) for p in self.level.tools[tool]])
        return GAP - pts[:, 1].min(), self.height - GAP - pts[:, 1].max()

    def _column(self, tool: str, xi: int) -> np.ndarray:
        """The legal y values of ``tool`` at x = ``xi`` (every COLUMN_STEP px), cached in this
        process; the bisection at the draw's own x makes a boundary exact."""
        key = (self.level.content_hash(), tool)
        cols = _COLUMNS.get(key)
        if cols is None:
            if len(_COLUMNS) >= _COLUMN_LEVELS * 3:
                _COLUMNS.popitem(last=False)
            cols = _COLUMNS[key] = {}
        else:
            _COLUMNS.move_to_end(key)
        if xi not in cols:
            ys = np.arange(0.0, self.height + 1.0, COLUMN_STEP)
            # even whole px: exact as int32, half the memory of floats
            cols[xi] = ys[self._legal(tool, np.column_stack([np.full_like(ys, xi), ys]))].astype(np.int32)
        return cols[xi]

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
