"""The Gymnasium environments: ``ToolsPlacementEnv`` (one episode = one placement) and
``ToolsAttemptsEnv`` (one episode = one level, one step = one placement).

Action: ``Dict(tool=Discrete(3), position=Box(0, 600, (2,), float32))``, the tool an index into
``Level.tool_order`` and the position in world coordinates (y up), as the game places a tool.
An illegal placement (§4.3: outside, or touching an object, goal area or block) is a no-op:
reward 0, ``info["legal"] = False``, not an attempt; ``max_illegal`` of them in a row truncate.
Reward ``"sparse"``: 1 on success, else 0; ``"distance"``: the paper's normalised minimum-distance
reward (:func:`virtualtools.reward`). Physics is deterministic unless ``noise`` is given, whose
per-simulation seeds come from ``np_random``, so ``reset(seed=...)`` fixes every episode.
"""

from __future__ import annotations

import inspect
from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np

from ..world.level import Level
from ..world.noise import NoiseModel
from ..world.outcome import Outcome
from ..world.reward import reward
from ..world.simulate import core_options, simulate
from . import features as F
from . import levels
from .raster import scene_image
from .view import EnvError, LevelView, action_space, parse_action

REWARDS = ("sparse", "distance")


class ToolsEnv(gym.Env):
    """Shared machinery of the two environments; use :class:`ToolsPlacementEnv` or
    :class:`ToolsAttemptsEnv`.

    Args:
        level: a :class:`Level`, a bundled level's name (``"Bridge_A"``) or a level file.
        level_path: a level file (instead of ``level``).
        template: a generator template's name (instead of a level). ``reset(seed=k)`` plays
            instance ``start_level + k`` (``start_level + k % num_levels`` with ``num_levels``),
            so with the defaults the level the setups call ``<Template>_k``; a reset without a
            seed draws the next instance seed from ``np_random``;
            ``reset(options={"instance_seed": k})`` plays instance k whatever the seed.
        num_levels: with a template, the number of instance seeds played (Procgen's
            ``num_levels``): seeds ``start_level .. start_level + num_levels - 1``; 0: unlimited.
        start_level: with a template, the first instance seed (Procgen's ``start_level``).
        max_attempts: legal placements per episode before truncation.
        max_illegal: illegal placements in a row that truncate the episode.
        history: attempts kept in the observation (0: no history keys).
        reward: ``"sparse"`` or ``"distance"``.
        noise: a :class:`NoiseModel` for noisy physics (seeds from ``np_random``), None: exact.
        image_size, tool_image_size: observation image sizes (S3.1: 90 and 30).
        max_objects: rows of the object-feature array.
        trajectory_summary: add the ``trajectory`` key (where the last attempt left the objects).
        info_paths: put the last attempt's ``path`` (name -> (n, 3) array of x, y, angle every
            0.1 world-s) and ``final_state`` in ``info``.
        max_time: world seconds per simulation.
        render_mode: None, ``"rgb_array"`` or ``"human"`` (a matplotlib window; under a
            non-interactive backend, e.g. headless, the figure is drawn but not shown).
        render_size: pixels of a rendered frame.

    ``reset(options=...)`` takes a dict of the keys in :meth:`option_keys` (``instance_seed``
    for a template env, none for a level env) and refuses any other. A closed env (``close()``)
    refuses ``reset`` and ``step``: make a new one.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 2}

    def __init__(
        self,
        level: Any = None,
        *,
        level_path: Any = None,
        template: str | None = None,
        num_levels: int = 0,
        start_level: int = 0,
        max_attempts: int = 10,
        max_illegal: int = 10,
        history: int = 10,
        reward: str = "sparse",
        noise: NoiseModel | None = None,
        image_size: int = 90,
        tool_image_size: int = 30,
        max_objects: int = 32,
        trajectory_summary: bool = False,
        info_paths: bool = False,
        max_time: float = 20.0,
        render_mode: str | None = None,
        render_size: int = 300,
        **unknown: Any,
    ):
        if unknown:
            known = [k for k in inspect.signature(ToolsEnv.__init__).parameters if k not in ("self", "unknown")]
            bad = ", ".join(sorted(unknown))
            raise EnvError(f"unknown argument(s) {bad}: the environments take {', '.join(known)}")
        for name, v, lo in (
            ("max_attempts", max_attempts, 1),
            ("max_illegal", max_illegal, 1),
            ("history", history, 0),
            ("image_size", image_size, 8),
            ("tool_image_size", tool_image_size, 4),
            ("max_objects", max_objects, 1),
            ("render_size", render_size, 8),
            ("num_levels", num_levels, 0),
            ("start_level", start_level, 0),
        ):
            if isinstance(v, bool) or not isinstance(v, int) or v < lo:
                raise EnvError(f"{name} must be an integer >= {lo}, got {v!r}")
        core_options(max_time, True, False)  # raises PlacementError naming a bad max_time
        if reward not in REWARDS:
            raise EnvError(f"reward must be one of {list(REWARDS)}, got {reward!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise EnvError(f"render_mode must be None or one of {self.metadata['render_modes']}, got {render_mode!r}")
        if noise is not None and not isinstance(noise, NoiseModel):
            raise EnvError(f"noise must be a NoiseModel or None, got {noise!r}")
        if template is not None and (level is not None or level_path is not None):
            raise EnvError("give a level or a template, not both")
        if template is None and (num_levels or start_level):
            raise EnvError(
                f"num_levels={num_levels} and start_level={start_level} choose a template's instances; "
                "this env plays one level (give template=...)"
            )
        self.max_attempts, self.max_illegal, self.history = max_attempts, max_illegal, history
        self.reward_type, self.noise, self.max_time = reward, noise, float(max_time)
        self.info_paths, self.trajectory_summary = bool(info_paths), bool(trajectory_summary)
        self.render_mode, self.render_size = render_mode, int(render_size)
        self._sizes = {"image_size": int(image_size), "tool_image_size": int(tool_image_size)}
        self._sizes["max_objects"] = int(max_objects)
        self.template = levels.check_template(template) if template is not None else None
        self.num_levels, self.start_level = num_levels, start_level
        self.view: LevelView | None = None
        self.instance_seed: int | None = None
        self._closed = False
        if self.template is None and not self.chooses_level:
            self.view = LevelView(levels.resolve(level, level_path), **self._sizes)
        self.observation_space = F.observation_space(**self._sizes, history=history, trajectory=self.trajectory_summary)
        # Templates build 600 x 600 worlds; a level file may declare other dims.
        self.action_space = action_space(self.view.level.world.dims if self.view else (600.0, 600.0))
        self._fig: Any = None
        self._clear()
        self._ended = True

    chooses_level = False  # a subclass that picks the level at each reset (the Fold env) sets it

    # ----- the episode -----------------------------------------------------------------------
    @property
    def level(self) -> Level | None:
        """The level being played (for a template env: the instance of the last reset)."""
        return self.view.level if self.view else None

    def _clear(self) -> None:
        self.attempts = 0
        self.illegal_in_row = 0
        self._history = np.zeros((self.history, len(F.HISTORY_FEATURES)), dtype=np.float32)
        self._history_mask = np.zeros(self.history, dtype=np.int8)
        self._trajectory = np.zeros((self._sizes["max_objects"] + 1, len(F.TRAJECTORY_FEATURES)), dtype=np.float32)
        self._last: tuple[str, tuple[float, float], Outcome] | None = None

    def option_keys(self) -> tuple[str, ...]:
        """The keys ``reset(options=...)`` takes: ``instance_seed`` for a template env."""
        return ("instance_seed",) if self.template is not None else ()

    def checked_options(self, options: Any) -> dict[str, Any]:
        """``options`` of a reset as a dict (None: empty); EnvError if it is not a dict or has a
        key this env does not take."""
        if options is None:
            return {}
        if not isinstance(options, Mapping):
            raise EnvError(f"reset options are a dict, got {options!r}")
        known = self.option_keys()
        unknown = sorted(str(k) for k in options if k not in known)
        if unknown:
            takes = f"it takes {', '.join(repr(k) for k in known)}" if known else "it takes none"
            raise EnvError(f"unknown reset option(s) {', '.join(repr(k) for k in unknown)} for this env: {takes}")
        return dict(options)

    def check_open(self) -> None:
        """EnvError if the env was closed."""
        if self._closed:
            raise EnvError("the environment is closed: make a new one (gymnasium.make) instead of reusing it")

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        self.check_open()
        opts = self.checked_options(options)
        super().reset(seed=seed)
        self.choose_level(seed, opts)
        self._clear()
        if self.trajectory_summary:
            self._trajectory = self._trajectory_now(None)
        self._ended = False
        info: dict[str, Any] = {"level": self.level.name}
        if self.instance_seed is not None:
            info["instance_seed"] = self.instance_seed
        if self.render_mode == "human":
            self.render()
        return self._observation(), info

    def choose_level(self, seed: int | None, options: dict[str, Any]) -> None:
        """Set the level of the episode a reset begins (after ``np_random`` was seeded): a
        template env's instance; a level env keeps its level."""
        if self.template is not None:
            self._draw_instance(seed, options.get("instance_seed"))

    def _draw_instance(self, seed: int | None, chosen: Any = None) -> None:
        from ..levels.generators import GenerationFailed

        if chosen is not None:
            if isinstance(chosen, bool) or not isinstance(chosen, int | np.integer) or chosen < 0:
                raise EnvError(f"options['instance_seed'] is a non-negative integer, got {chosen!r}")
            self._use_instance(int(chosen), "options['instance_seed']")
            return
        if seed is not None:  # instance k, the setups' <Template>_k (shifted and wrapped as asked)
            k = int(seed) % self.num_levels if self.num_levels else int(seed)
            self._use_instance(self.start_level + k, f"reset(seed={seed})")
            return
        for _ in range(levels.MAX_GENERATION_TRIES):
            s = self.start_level + int(self.np_random.integers(self.num_levels or 2**31))
            try:
                level = levels.generated(self.template, s)
            except GenerationFailed:
                continue
            self.view, self.instance_seed = LevelView(level, **self._sizes), s
            return
        raise EnvError(f"template {self.template!r}: {levels.MAX_GENERATION_TRIES} instance seeds in a row failed")

    def _use_instance(self, s: int, asked: str) -> None:
        from ..levels.generators import GenerationFailed

        try:
            level = levels.generated(self.template, s)
        except GenerationFailed as e:
            raise EnvError(
                f"template {self.template!r} has no instance for seed {s} ({asked}): {e}; "
                "reset with another seed (or without one, which skips seeds that fail)"
            ) from None
        self.view, self.instance_seed = LevelView(level, **self._sizes), s

    def step(self, action: Any):
        tool_i, pos, seed = self.prepare(action)
        out = simulate(
            self.level,
            self.view.tools[tool_i],
            pos,
            noise=self.noise,
            seed=seed,
            path=self.wants_path,
            max_time=self.max_time,
        )
        return self.apply(tool_i, pos, out)

    @property
    def wants_path(self) -> bool:
        """Whether a step records the trajectory (for ``info_paths`` and rendering)."""
        return self.info_paths or self.render_mode is not None

    def prepare(self, action: Any) -> tuple[int, tuple[float, float], int | None]:
        """The first half of a step: the action checked, and the noise seed drawn."""
        self.check_open()
        if self.view is None or self._ended:
            raise EnvError("the episode has ended or not begun: call reset() first")
        tool_i, pos = parse_action(action)
        seed = int(self.np_random.integers(2**32)) if self.noise is not None else None
        return tool_i, pos, seed

    def apply(self, tool_i: int, pos: tuple[float, float], out: Outcome):
        """The second half of a step, given the simulation's outcome (the batched env runs the
        simulations of all its envs in one call between the two halves)."""
        tool = self.view.tools[tool_i]
        self._last = (tool, pos, out)
        info = self.outcome_info(out, tool, pos)
        if not out.legal:
            self.illegal_in_row += 1
            r, terminated, truncated = 0.0, False, self.illegal_in_row >= self.max_illegal
        else:
            self.attempts += 1
            self.illegal_in_row = 0
            r = self._reward(out)
            if self.history:
                row = F.history_row(tool_i, pos, self.level.world.dims, out.success, info["distance"])
                self._history = np.concatenate([row[None], self._history[:-1]])
                self._history_mask = np.concatenate([[1], self._history_mask[:-1]]).astype(np.int8)
            if self.trajectory_summary:
                self._trajectory = self._trajectory_now((tool, pos, out))
            terminated = bool(out.success) or self.ends_on_placement
            truncated = not terminated and self.attempts >= self.max_attempts
        info.update(attempts=self.attempts, illegal_in_row=self.illegal_in_row)
        self._ended = terminated or truncated
        if self.render_mode == "human":
            self.render()
        return self._observation(), r, terminated, truncated, info

    ends_on_placement = False  # ToolsPlacementEnv: any legal placement ends the episode

    def _reward(self, out: Outcome) -> float:
        if self.reward_type == "sparse":
            return float(out.success)
        return float(reward(self.level, out, noise=self.noise))

    def outcome_info(self, out: Outcome, tool: str, pos: tuple[float, float]) -> dict[str, Any]:
        """The ``info`` of a step: the placement, its legality and what the run did."""
        info: dict[str, Any] = {
            "legal": bool(out.legal),
            "tool": tool,
            "position": (float(pos[0]), float(pos[1])),
            "success": bool(out.success),
        }
        if not out.legal:
            info.update(reason=out.reason.value if out.reason else None, blocker=out.blocker)
            return info
        info.update(
            time=float(out.time),
            min_distance=float(out.min_distance),
            distance=self.view.normalised_distance(out, self.noise),
        )
        if self.info_paths:
            info["path"] = {n: a.copy() for n, a in out.path.states.items()} if out.path else {}
            info["final_state"] = dict(out.final_state or {})
        return info

    def _trajectory_now(self, last: tuple[str, tuple[float, float], Outcome] | None) -> np.ndarray:
        initial = self.view.initial_positions()
        if last is None:
            return F.trajectory_rows(self.level, self._sizes["max_objects"], initial, None, None)
        tool, pos, out = last
        start = self.view.placed_start(tool, pos)
        return F.trajectory_rows(self.level, self._sizes["max_objects"], initial, out.final_state, start)

    def _observation(self) -> dict[str, np.ndarray]:
        v = self.view
        obs = {
            "image": v.image.copy(),
            "tools": v.tool_images.copy(),
            "objects": v.objects.copy(),
            "object_mask": v.object_mask.copy(),
        }
        if self.history:
            obs["history"] = self._history.copy()
            obs["history_mask"] = self._history_mask.copy()
        if self.trajectory_summary:
            obs["trajectory"] = self._trajectory.copy()
        return obs

    def no_action(self, *, path: bool = False) -> Outcome:
        """The level run with nothing placed (the reward's baseline), deterministic physics."""
        if self.view is None:
            raise EnvError("no level yet: call reset() first")
        return simulate(self.level, None, (0.0, 0.0), path=path, max_time=self.max_time)  # type: ignore[arg-type]

    # ----- rendering -------------------------------------------------------------------------
    def render(self):
        """``rgb_array``: the scene with the last placement and its objects' paths; ``human``:
        the same frame in a matplotlib figure."""
        if self.render_mode is None:
            gym.logger.warn("render() without a render_mode: pass render_mode='rgb_array' or 'human'")
            return None
        if self.view is None:
            raise EnvError("no level yet: call reset() first")
        placement = paths = None
        if self._last is not None:
            tool, pos, out = self._last
            placement = (tool, pos)
            paths = out.path.states if out.path is not None else None
        frame = scene_image(self.level, self.render_size, placement=placement, paths=paths)
        if self.render_mode == "rgb_array":
            return frame
        self._show(frame)
        return None

    def _show(self, frame: np.ndarray) -> None:
        import matplotlib.pyplot as plt

        if self._fig is None or not plt.fignum_exists(self._fig.number):
            self._fig, ax = plt.subplots(figsize=(4, 4))
            ax.set_axis_off()
            self._image_artist = ax.imshow(frame)
        else:
            self._image_artist.set_data(frame)
        if self._fig.canvas.required_interactive_framework:  # a window can be shown
            plt.pause(1 / self.metadata["render_fps"])
        else:
            self._fig.canvas.draw()

    def close(self) -> None:
        """Close the env (its matplotlib window, if any); a closed env refuses ``reset`` and
        ``step``. Closing again does nothing."""
        self._closed = True
        if self._fig is not None:
            import matplotlib.pyplot as plt

            plt.close(self._fig)
            self._fig = None

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_fig"] = None  # a figure is a window, not state
        state.pop("_image_artist", None)
        return state


class ToolsPlacementEnv(ToolsEnv):
    """One episode = one placement: the first legal placement ends it (terminated), illegal
    ones are no-ops (``max_illegal`` in a row truncate). No history in the observation unless
    asked for. Arguments as :class:`ToolsEnv`."""

    ends_on_placement = True

    def __init__(self, level: Any = None, *, history: int = 0, **kwargs: Any):
        if "max_attempts" in kwargs:
            raise EnvError(
                f"a placement env's episode is one placement: it takes no max_attempts (got {kwargs['max_attempts']!r})"
            )
        super().__init__(level, history=history, max_attempts=1, **kwargs)


class ToolsAttemptsEnv(ToolsEnv):
    """One episode = one level, one step = one placement: terminated on success, truncated after
    ``max_attempts`` legal placements (default 10, the human protocol) or ``max_illegal``
    illegal ones in a row. Arguments as :class:`ToolsEnv`."""

    def __init__(self, level: Any = None, *, max_attempts: int = 10, history: int | None = None, **kwargs: Any):
        super().__init__(
            level, max_attempts=max_attempts, history=max_attempts if history is None else history, **kwargs
        )


def make_level_env(level_path: Any, mode: str = "attempts", **kwargs: Any) -> ToolsEnv:
    """The environment of a user's level file: ``mode`` ``"attempts"`` or ``"place"``."""
    classes = {"attempts": ToolsAttemptsEnv, "place": ToolsPlacementEnv}
    if mode not in classes:
        raise EnvError(f"mode must be one of {list(classes)}, got {mode!r}")
    return classes[mode](level_path=level_path, **kwargs)
