"""What SSUP thought: one run told as the paper's Figs. 3 and 4 tell it (``vtools explain``).

A run is replayed exactly as the runner plays it (the same seed from the sweep's seed, the
level's trial name and the run's index, up to 11 placements) with ``run_ssup``'s trace on. The
picture has one panel for the initial samples from the prior and one per real placement, each
drawn over the level:

* the policy's Gaussian per tool, 1 sd, dashed before the placement's update and solid after
  it (the line width is the tool's probability);
* the proposals imagined before the placement, coloured by their mean imagined reward;
* the counterfactuals (the other tools at the placed position), as diamonds beside it, and
  their imagined rewards in the title;
* the placement taken, as a star (green when it solved the level, red when not), with the
  trajectory of every body, and why it was taken (over the threshold, the best untried, ...).

The animation plays the same, step by step: the proposals one by one, the placement and its
run, then the update.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..world import Level, Outcome
from .base import MAX_ATTEMPTS, Environment, run_seed
from .ssup import SSUPConfig, run_ssup, variant

Action = tuple[str, tuple[float, float]]


@dataclass
class Step:
    """One real placement and what led to it."""

    index: int
    policy_before: dict[str, Any] | None
    proposals: list[tuple[Action, float]]
    action: Action
    reward: float
    success: bool
    why: str
    outcome: Outcome
    simulations: int
    counterfactuals: list[tuple[Action, float]] = field(default_factory=list)
    policy_after: dict[str, Any] | None = None


@dataclass
class Explanation:
    """A whole run: the initial samples, the starting policy and every placement."""

    level: Level
    trial: str
    agent: str
    seed: int
    run: int
    config: SSUPConfig
    init: list[tuple[Action, float]]
    start: dict[str, Any] | None
    steps: list[Step]

    @property
    def solved(self) -> bool:
        return any(s.success for s in self.steps[:MAX_ATTEMPTS])


def explain(
    level: Level, trial: str, *, agent: str = "ssup", seed: int = 0, run: int = 0, config: SSUPConfig | None = None
) -> Explanation:
    """Play run ``run`` of ``agent`` (SSUP or an ablation) on ``level`` as a sweep with ``seed``
    plays it, recording its thoughts."""
    cfg = variant(agent, config)
    env = Environment(level, MAX_ATTEMPTS + 1)  # as the runner plays: the 11th placement recorded
    init: list[tuple[Action, float]] = []
    steps: list[Step] = []
    state: dict[str, Any] = {"start": None, "policy": None, "proposals": []}

    def trace(kind: str, **d: Any) -> None:
        if kind == "init":
            init.extend(zip(d["actions"], d["rewards"]))
        elif kind == "policy" and d["when"] == "start":
            state["start"] = state["policy"] = d["policy"]
        elif kind == "policy":  # after a placement's update
            steps[-1].policy_after = state["policy"] = d["policy"]
        elif kind == "proposal":
            state["proposals"].append((d["action"], d["reward"]))
        elif kind == "place":
            steps.append(
                Step(
                    len(steps) + 1,
                    state["policy"],
                    state["proposals"],
                    d["action"],
                    float(d["reward"]),
                    d["success"],
                    d["why"],
                    d["outcome"],
                    d["simulations"],
                )
            )
            state["proposals"] = []
        elif kind == "counterfactual":
            steps[-1].counterfactuals = list(zip(d["actions"], d["rewards"]))

    rng = np.random.default_rng(run_seed(seed, trial, run))
    run_ssup(env, cfg, rng, trace=trace)
    return Explanation(level, trial, agent, seed, run, cfg, init, state["start"], steps)


# ----- pictures ----------------------------------------------------------------------------------
REWARD_CMAP = "viridis"


def _ellipses(ax, policy: dict[str, Any] | None, level: Level, *, dashed: bool) -> None:
    from matplotlib.patches import Ellipse

    from ..render.scene import tool_color

    if policy is None:
        return
    for i, tool in enumerate(policy["tools"]):
        (mx, my), (sx, sy), p = policy["mean"][i], policy["sd"][i], float(policy["probs"][i])
        color = tool_color(tool, level.tool_order)
        dash = "--" if dashed else "-"
        ax.add_patch(
            Ellipse((mx, my), 2 * sx, 2 * sy, fill=False, edgecolor=color, lw=0.6 + 3.0 * p, ls=dash, zorder=6)
        )
        ax.scatter(mx, my, s=14, marker="+", color=color, zorder=6)


def _marks(ax, items: list[tuple[Action, float]], marker: str, size: float, level: Level, dx: float = 0.0) -> None:
    from matplotlib import colormaps

    from ..render.scene import tool_color

    if not items:
        return
    cmap = colormaps[REWARD_CMAP]
    for k, ((tool, (x, y)), r) in enumerate(items):
        x += dx * (k + 1)  # counterfactuals share the placement's position: set them beside it
        ax.scatter(
            x,
            y,
            s=size,
            marker=marker,
            color=cmap(float(np.clip(r, 0, 1))),
            edgecolors=tool_color(tool, level.tool_order),
            linewidths=1.4,
            zorder=7,
        )


def _panel(ax, expl: Explanation, step: Step | None, *, upto: int | None = None, after: bool = True) -> None:
    """One panel: the initial samples (``step`` None) or a placement, its proposals up to ``upto``."""
    from ..render.motion import draw_paths
    from ..render.scene import draw_level, tool_color

    level = expl.level
    if step is None:
        draw_level(ax, level)
        _marks(ax, expl.init, "o", 36, level)
        _ellipses(ax, expl.start, level, dashed=False)
        ax.set_title(f"{len(expl.init)} initial samples from the prior\nand the policy they start", fontsize=7)
        return
    placed = upto is None
    draw_level(ax, level, placement=step.action if placed else None)
    _ellipses(ax, step.policy_before, level, dashed=True)
    _marks(ax, step.proposals[:upto], "o", 30, level)
    if placed:
        draw_paths(ax, step.outcome, tool_color(step.action[0], level.tool_order), lw=1.0)
        x, y = step.action[1]
        ax.scatter(x, y, s=260, marker="*", color="limegreen" if step.success else "red", edgecolors="black", zorder=9)
        if after:
            _marks(ax, step.counterfactuals, "D", 50, level, dx=28.0)
            _ellipses(ax, step.policy_after, level, dashed=False)
    if not placed:  # imagining, before the placement
        ax.set_title(f"placement {step.index}: imagining, {upto} of {len(step.proposals)} proposals", fontsize=7)
        return
    tool, (x, y) = step.action
    verdict = "solved" if step.success else f"reward {step.reward:.2f}"
    others = ", ".join(f"{t} {r:.2f}" for (t, _), r in step.counterfactuals)
    ax.set_title(
        f"placement {step.index}: {tool} at ({x:.0f}, {y:.0f}), {verdict}\n{len(step.proposals)} imagined; {step.why}"
        + (f"\nthe other tools there, imagined: {others}" if others else ""),
        fontsize=7,
    )


def draw_explanation(expl: Explanation, out: str | Path, *, columns: int = 4) -> Path:
    """The whole run in one PNG (module note)."""
    from matplotlib import colormaps
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    from ..render.scene import tool_color

    panels = [None, *expl.steps]
    cols = min(columns, len(panels))
    rows = -(-len(panels) // cols)
    fig = Figure(figsize=(3.3 * cols + 0.8, 3.5 * rows + 0.9), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    axes = np.atleast_1d(fig.subplots(rows, cols, squeeze=False)).ravel()
    for ax, step in zip(axes, panels, strict=False):
        _panel(ax, expl, step)
    for ax in axes[len(panels) :]:
        ax.set_visible(False)
    level = expl.level
    keys = [
        Line2D([], [], color=tool_color(t, level.tool_order), lw=2, label=f"{t}: policy, 1 sd (dashed: before)")
        for t in level.tool_order
    ]
    keys += [
        Line2D([], [], marker="o", ls="", color="0.5", label="imagined proposal (fill: mean reward)"),
        Line2D([], [], marker="D", ls="", color="0.5", label="counterfactual (the other tools at the placement)"),
        Line2D([], [], marker="*", ls="", color="red", markersize=12, label="placement taken"),
    ]
    fig.legend(handles=keys, loc="outside lower center", ncols=3, fontsize=7)
    fig.colorbar(
        ScalarMappable(Normalize(0, 1), colormaps[REWARD_CMAP]), ax=axes.tolist(), shrink=0.5, label="imagined reward"
    )
    outcome = "solved" if expl.solved else "unsolved"
    n = min(len(expl.steps), MAX_ATTEMPTS)
    fig.suptitle(
        f"{expl.agent} on {expl.trial}, run {expl.run} of seed {expl.seed}: {outcome} in "
        f"{n} placement{'' if n == 1 else 's'}",
        fontsize=10,
    )
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=100)
    return out


def animate_explanation(expl: Explanation, out: str | Path, *, size: int = 420) -> Path:
    """The run as a GIF: the initial samples, then for each placement its proposals one by one,
    the placement and its trajectory, and the update (module note)."""
    from matplotlib.animation import FuncAnimation, PillowWriter
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    frames: list[tuple[Step | None, int | None, bool]] = [(None, None, True)] * 3
    for step in expl.steps:
        frames += [(step, k, False) for k in range(len(step.proposals) + 1)]
        frames += [(step, None, False)] * 3 + [(step, None, True)] * 4
    fig = Figure(figsize=(size / 100, size / 100 + 0.6), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0, 0, 1, size / (size + 60)))

    def draw(i: int) -> None:
        ax.clear()
        step, upto, after = frames[i]
        _panel(ax, expl, step, upto=upto, after=after)

    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    FuncAnimation(fig, draw, frames=len(frames), interval=400).save(str(out), writer=PillowWriter(fps=3))
    return out
