"""Drawing levels: one renderer for the envs, the command line and the analysis report."""

from .scene import draw_level, render_level

__all__ = ["draw_level", "render_level"]
