"""Drawing one placement in motion: its trajectory as a still (PNG) or an animation (GIF).

The input is a simulated :class:`~virtualtools.world.Outcome` with its path
(``simulate(..., path=True)``); every dynamic body's centroid is traced, the placed tool in the
tool colour.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..errors import DependencyNotInstalled, VirtualToolsError
from ..world.level import Level
from ..world.outcome import Outcome
from .scene import TOOL_COLOR, draw_level

MAX_FRAMES = 120  # longer runs are subsampled so a GIF stays small


def outcome_text(outcome: Outcome) -> str:
    """One line that says what happened: illegal (and why), success at t, or failure."""
    if not outcome.legal:
        reason = outcome.reason.value if outcome.reason else "illegal"
        return f"illegal ({reason}{': ' + outcome.blocker if outcome.blocker else ''})"
    if outcome.success:
        return f"success at t = {outcome.time:.1f} s"
    return f"failure (t = {outcome.time:.1f} s, min distance {outcome.min_distance:.1f} px)"


def draw_paths(ax, outcome: Outcome, tool_color: str = TOOL_COLOR, lw: float = 1.2) -> None:
    """Trace every moving body's centroid over ``outcome.path`` on ``ax`` (the placed tool in
    ``tool_color``, the others red), with a dot where each ends."""
    if outcome.path is None:
        return
    for name, states in outcome.path.states.items():
        color = tool_color if name == "PLACED" else "tab:red"
        ax.plot(states[:, 0], states[:, 1], color=color, lw=lw, alpha=0.85, zorder=6)
        ax.plot(states[-1, 0], states[-1, 1], "o", color=color, ms=lw * 2.5, zorder=7)


def _figure(size: int) -> tuple[Figure, object]:
    dpi = 100
    fig = Figure(figsize=(size / dpi, size / dpi), dpi=dpi)
    FigureCanvasAgg(fig)
    return fig, fig.add_axes((0, 0, 1, 1))


def render_trajectory(
    level: Level,
    tool: str,
    position: Sequence[float],
    outcome: Outcome,
    path: str | Path,
    *,
    size: int = 500,
    title: str | None = None,
) -> Path:
    """Write a PNG of ``level`` with ``tool`` placed at ``position`` and every moving body's
    trajectory from ``outcome.path`` (a dot marks where each ends). Returns the file written."""
    fig, ax = _figure(size)
    draw_level(ax, level, placement=(tool, position))
    draw_paths(ax, outcome)
    label = title or f"{level.name or 'level'}: {tool} at ({position[0]:g}, {position[1]:g})"
    ax.text(0.5, 0.98, f"{label}\n{outcome_text(outcome)}", transform=ax.transAxes, ha="center", va="top", fontsize=9)
    out = Path(path)
    fig.savefig(out, format="png", dpi=100)
    return out


def animate_trajectory(
    level: Level,
    tool: str,
    position: Sequence[float],
    outcome: Outcome,
    path: str | Path,
    *,
    size: int = 400,
    title: str | None = None,
) -> Path:
    """Write a GIF of the run in ``outcome.path`` (world time, subsampled to at most
    :data:`MAX_FRAMES` frames), with matplotlib's Pillow writer. Returns the file written."""
    try:
        import PIL  # noqa: F401, PLC0415
        from matplotlib.animation import FuncAnimation, PillowWriter  # noqa: PLC0415
    except ImportError:
        raise DependencyNotInstalled("--gif needs Pillow (it comes with matplotlib): pip install pillow") from None
    if outcome.path is None or not outcome.path.states:
        raise VirtualToolsError(f"{tool} at {tuple(position)}: nothing to animate ({outcome_text(outcome)})")
    states = outcome.path.states
    n = len(outcome.path.times)
    step = max(1, -(-n // MAX_FRAMES))
    frames = list(range(0, n, step))
    if frames[-1] != n - 1:
        frames.append(n - 1)
    fig, ax = _figure(size)
    label = title or f"{level.name or 'level'}: {tool} at ({position[0]:g}, {position[1]:g})"

    def draw(i: int) -> None:
        ax.clear()
        pose = {name: tuple(float(v) for v in s[i]) for name, s in states.items()}
        draw_level(ax, level, placement=(tool, position), state=pose)
        t = i * outcome.path.dt
        ax.text(0.5, 0.98, f"{label}\nt = {t:.1f} s", transform=ax.transAxes, ha="center", va="top", fontsize=9)

    anim = FuncAnimation(fig, draw, frames=frames, interval=100 * step)
    out = Path(path)
    anim.save(str(out), writer=PillowWriter(fps=max(1, round(10 / step))))
    return out
