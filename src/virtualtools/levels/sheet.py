"""Contact sheets: one thumbnail per level, titled with its name, via ``virtualtools.render``."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

from ..world import Level


def contact_sheet(
    levels: Sequence[Level],
    out: str | Path,
    *,
    columns: int = 6,
    thumb: float = 2.0,
    titles: Sequence[str] | None = None,
) -> Path:
    """Draw ``levels`` in a grid (``thumb`` inches per cell) into the PNG ``out``."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: PLC0415
    from matplotlib.figure import Figure  # noqa: PLC0415

    from ..render import draw_level  # noqa: PLC0415

    n = max(1, len(levels))
    cols = min(columns, n)
    rows = math.ceil(n / cols)
    fig = Figure(figsize=(cols * thumb, rows * (thumb + 0.25)), dpi=100)
    FigureCanvasAgg(fig)
    for i, level in enumerate(levels):
        ax = fig.add_subplot(rows, cols, i + 1)
        draw_level(ax, level, show_tools=True)
        ax.set_title(titles[i] if titles else (level.name or f"level {i}"), fontsize=8)
    fig.tight_layout()
    out = Path(out)
    fig.savefig(out, format="png")
    return out
