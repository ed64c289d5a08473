"""Drawing levels: one renderer for the envs, the command line and the analysis report."""

from .motion import animate_trajectory, render_trajectory
from .scene import draw_level, render_level

__all__ = ["animate_trajectory", "draw_level", "render_level", "render_trajectory"]
