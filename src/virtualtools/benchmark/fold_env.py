"""Environments over the benchmark's levels (docs/envs.md, "The benchmark's levels"):

* :class:`FoldEnv`, ``VirtualTools/Fold-v0``: one split (``"train"`` or ``"test"``) of one fold of a
  setup; each reset plays one of the split's levels, drawn from ``np_random`` (so
  ``reset(seed=s)`` fixes it) or named by ``reset(options={"level": name})``.
* :func:`make_paper_env`, ``VirtualTools/Paper-<Level>-Attempts-v0`` and ``-Place-v0``: one of the
  paper's 20 levels with people's data, by its name in the setups manifest.

Levels are built by :meth:`Setups.level`: a generated instance checked against its recorded
content hash, a level with people's data read from ``levels_dir`` and checked against its
recorded SHA-256 (Launch_A and Launch_B come from the swapped files, as the manifest records).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..envs.core import ToolsAttemptsEnv, ToolsEnv, ToolsPlacementEnv
from ..envs.registration import env_id
from ..envs.view import EnvError, LevelView
from .setups import SETUP_NAMES, load_setups

SPLITS = ("train", "test")
LEVELS_DIR_HINT = 'levels_dir="../shared/tool-games/levels" (the folder that holds Original/ and Fork/)'


def _names(names: tuple[str, ...], at_most: int = 6) -> str:
    shown = ", ".join(names[:at_most])
    return shown + (f", … ({len(names)} in all)" if len(names) > at_most else "")


def _levels_dir(levels_dir: Any, what: str) -> Path:
    if not isinstance(levels_dir, str | Path) or not Path(levels_dir).is_dir():
        raise EnvError(f"{what}: levels_dir={levels_dir!r} is not a folder; pass {LEVELS_DIR_HINT}")
    return Path(levels_dir)


class FoldEnv(ToolsAttemptsEnv):
    """The levels of one split of one fold of a benchmark setup, one level per episode.

    Args:
        setup: ``"within_template"``, ``"cross_template"`` or ``"generated_to_people"``.
        fold: the fold, 0..9.
        split: ``"train"`` or ``"test"``.
        levels_dir: the published levels folder (``../shared/tool-games/levels``); needed when
            the split holds levels with people's data (the test split of ``generated_to_people``).
        **kwargs: as :class:`ToolsAttemptsEnv` (``max_attempts``, ``reward``, ``history``, ``noise``, …).

    ``levels`` holds the split's level names. Each reset plays one of them, drawn uniformly from
    ``np_random``; ``reset(options={"level": name})`` plays that one (refused if it is not in the
    split). ``info["level"]`` names it. Observation and action spaces are ToolsAttemptsEnv's.
    """

    chooses_level = True

    def __init__(
        self,
        setup: str | None = None,
        fold: int | None = None,
        split: str = "train",
        levels_dir: str | Path | None = None,
        **kwargs: Any,
    ):
        for key in ("level", "level_path", "template"):
            if key in kwargs:
                raise EnvError(f"the Fold env plays its split's levels; it takes no {key}= (got {kwargs[key]!r})")
        setups = load_setups()
        if setup not in SETUP_NAMES:
            raise EnvError(f"setup must be one of {', '.join(SETUP_NAMES)}, got {setup!r}")
        n_folds = len(setups.setup(setup))
        if isinstance(fold, bool) or not isinstance(fold, int | np.integer) or not 0 <= fold < n_folds:
            raise EnvError(f"fold must be an integer in 0..{n_folds - 1}, got {fold!r}")
        if split not in SPLITS:
            raise EnvError(f"split must be 'train' or 'test', got {split!r}")
        f = setups.fold(setup, int(fold))
        names = f.train if split == "train" else f.test
        where = f"the {split} split of {setup} fold {int(fold)}"
        people = tuple(n for n in names if n in setups.people)
        if people and levels_dir is None:
            raise EnvError(
                f"{where} holds {len(people)} levels with people's data ({_names(people)}): pass {LEVELS_DIR_HINT}"
            )
        super().__init__(None, **kwargs)
        self.setup, self.fold, self.split = setup, int(fold), split
        self.levels: tuple[str, ...] = tuple(names)
        self.levels_dir = _levels_dir(levels_dir, where) if levels_dir is not None else None
        self.level_name: str | None = None
        self._where = where
        self._setups = setups
        self._views: dict[str, LevelView] = {}

    def option_keys(self) -> tuple[str, ...]:
        """The keys ``reset(options=...)`` takes: ``level``."""
        return ("level",)

    def choose_level(self, seed: int | None, options: dict[str, Any]) -> None:
        """The named level, or one of the split's drawn from ``np_random``."""
        name = options.get("level")
        if name is None:
            name = self.levels[int(self.np_random.integers(len(self.levels)))]
        elif not isinstance(name, str) or name not in self.levels:
            raise EnvError(
                f"options['level']={name!r} is not a level of {self._where}: its levels are {_names(self.levels)}"
            )
        if name not in self._views:
            level = self._setups.level(name, self.levels_dir)
            self._views[name] = LevelView(level, **self._sizes)
        self.view, self.level_name = self._views[name], name


def make_paper_env(level: str, mode: str = "attempts", levels_dir: str | Path | None = None, **kwargs: Any) -> ToolsEnv:
    """The environment of the paper's level ``level`` (a name of the setups manifest's levels
    with people's data), read from ``levels_dir`` and checked against the manifest's SHA-256;
    ``mode`` ``"attempts"`` or ``"place"``; other arguments as the env class."""
    classes = {"attempts": ToolsAttemptsEnv, "place": ToolsPlacementEnv}
    if mode not in classes:
        raise EnvError(f"mode must be one of {list(classes)}, got {mode!r}")
    setups = load_setups()
    if level not in setups.people:
        raise EnvError(f"{level!r} is not one of the paper's levels with people's data: {', '.join(setups.people)}")
    name = env_id(f"Paper-{level}-{mode.capitalize()}")
    if levels_dir is None:
        raise EnvError(f"{name} plays the published level file: pass {LEVELS_DIR_HINT}")
    return classes[mode](setups.level(level, _levels_dir(levels_dir, name)), **kwargs)
