"""Fig. 7 / S3: where people and a model place tools, over a rendering of each level.

The model's placements are the background (a density per tool, in the tool's colour), people's
are points; the top row shows first placements, the bottom row the placements that solved the
level. Trial names map to level files by name, except that in the published release Launch_A and
Launch_B are swapped (rows labelled Launch_A were played on ``Launch_B.json``): see
:data:`PUBLISHED_LAUNCH_SWAP` and :func:`level_files`.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure
from matplotlib.patches import Polygon
from scipy.stats import gaussian_kde

from ..errors import LevelError
from ..render import draw_level
from ..render.scene import EXTRA_TOOL_COLORS, TOOL_COLORS, tool_color  # noqa: F401 (re-exported)
from ..world import Level, load_level
from ..world.files import LAUNCH_SWAP, trial_level_files
from .loading import DataError, Dataset

# One definition for the whole package (world/files.py); kept here under its old name.
PUBLISHED_LAUNCH_SWAP = LAUNCH_SWAP
ROW_TITLES = {"first": "first placement", "solving": "solving placement"}


def level_files(
    dirs: Iterable[str | Path],
    *,
    aliases: Mapping[str, str] | None = PUBLISHED_LAUNCH_SWAP,
    overrides: Mapping[str, str | Path] | None = None,
) -> dict[str, Path]:
    """Trial name -> level JSON, searching ``dirs`` recursively by file stem.

    ``aliases`` maps a trial name to the stem of the file it was played on (by default the
    published Launch_A/B swap; pass ``{}`` for files whose names match the data). ``overrides``
    maps trial names to explicit paths and wins over both. The search is
    :func:`virtualtools.world.files.trial_level_files`; a bad path is a :class:`DataError`.
    """
    try:
        return trial_level_files(dirs, launch_swap=False, aliases=aliases, overrides=overrides)
    except LevelError as e:
        raise DataError(str(e)) from None


def load_levels(files: Mapping[str, Path], names: Iterable[str]) -> dict[str, Level]:
    """Load the level of each trial in ``names``; a missing one is a :class:`DataError`."""
    missing = [n for n in names if n not in files]
    if missing:
        raise DataError(f"no level file for trial(s) {missing}; level files found: {sorted(files)[:25]}")
    return {n: load_level(files[n]) for n in names}


def placement_maps(
    people: Dataset | None,
    model: Dataset | None,
    levels: Mapping[str, Level],
    *,
    names: Sequence[str] | None = None,
    which: Sequence[str] = ("first", "solving"),
    panel: float = 2.6,
) -> Figure:
    """One column per level in ``names`` (default: all of ``levels``), one row per kind in
    ``which`` (``"first"``, ``"solving"``); people as points, the model as shaded density. Without
    people (None), the model's placements are drawn as its density and as points."""
    names = list(names or levels)
    unknown = [w for w in which if w not in ROW_TITLES]
    if unknown:
        raise ValueError(f"which must name rows among {list(ROW_TITLES)}, got {unknown}")
    source = people if people is not None else model
    if source is None or source.placements is None:
        raise DataError("has no placements to map", path=None if source is None else source.source)
    fig = Figure(figsize=(panel * 1.2 * len(names), panel * len(which) + 0.6), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(which), len(names), squeeze=False)
    for j, name in enumerate(names):
        level = levels[name]
        for i, kind in enumerate(which):
            ax = axes[i][j]
            draw_level(ax, level)
            if model is not None and model.placements is not None:
                _density(ax, _select(model.placements, name, kind), level)
            _points(ax, _select(source.placements, name, kind), level, small=people is None)
            ax.set_title(f"{name}: {ROW_TITLES[kind]}", fontsize=8)
        _tool_key(axes[0][j], level)
    if people is None:
        who = f"{model.name} (points and shading)"
    else:
        who = f"people (points) vs {model.name} (shading)" if model is not None else "people"
    fig.suptitle(f"Placements: {who}; colour = tool", fontsize=9)
    return fig


def _select(placements, level: str, kind: str):
    rows = placements[placements["level"] == level]
    return rows[rows[kind]]


def _points(ax, rows, level: Level, small: bool = False) -> None:
    for tool, g in rows.groupby("tool"):
        ax.scatter(
            g["x"],
            g["y"],
            s=5 if small else 12,
            color=tool_color(str(tool), level.tool_order),
            edgecolors="black",
            linewidths=0.4,
            zorder=8,
        )


def _density(ax, rows, level: Level, grid: int = 80) -> None:
    """Per tool, a Gaussian KDE of the placements weighted by the tool's share, drawn as its
    colour with alpha rising with density (all tools on one scale)."""
    if rows.empty:
        return
    width, height = level.world.dims
    gx, gy = np.meshgrid(np.linspace(0, width, grid), np.linspace(0, height, grid))
    layers = []
    for tool, g in rows.groupby("tool"):
        pts = np.vstack([g["x"].to_numpy(float), g["y"].to_numpy(float)])
        share = len(g) / len(rows)
        try:
            dens = gaussian_kde(pts, bw_method=0.25)(np.vstack([gx.ravel(), gy.ravel()])).reshape(grid, grid)
        except (np.linalg.LinAlgError, ValueError):  # too few or collinear points: show them instead
            ax.scatter(
                pts[0], pts[1], s=6, marker="s", color=tool_color(str(tool), level.tool_order), alpha=0.5, zorder=6
            )
            continue
        layers.append((str(tool), dens * share))
    if not layers:
        return
    top = max(d.max() for _, d in layers) or 1.0
    for tool, dens in layers:
        rgba = np.zeros((grid, grid, 4))
        rgba[..., :3] = to_rgb(tool_color(tool, level.tool_order))
        near = np.clip(dens / top, 0, 1)
        rgba[..., 3] = np.where(near < 0.04, 0.0, 0.85 * near**0.6)  # no haze from far tails
        # Under the objects (z 2-3), over the blocks: tools cannot be placed inside objects anyway.
        ax.imshow(rgba, extent=(0, width, 0, height), origin="lower", zorder=1.5, interpolation="bilinear")
    ax.set_xlim(0, width)
    ax.set_ylim(0, height)


def _tool_key(ax, level: Level) -> None:
    """The level's tools, in their colours, stacked in a strip to the right of the panel (drawn at
    one common scale, so their sizes compare)."""
    key = ax.inset_axes((1.02, 0.0, 0.2, 1.0))
    order = level.tool_order
    cell = max(max(abs(c) for p in level.tools[n] for xy in p for c in xy) for n in order) * 2.3
    for k, name in enumerate(order):
        cy = cell * (len(order) - k - 0.5)
        for p in level.tools[name]:
            key.add_patch(Polygon([(cell / 2 + x, cy + y) for x, y in p], closed=True, color=tool_color(name, order)))
    key.set_xlim(0, cell)
    key.set_ylim(0, cell * len(order))
    key.set_aspect("equal", anchor="W")
    key.axis("off")
