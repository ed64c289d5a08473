"""Gymnasium environments of the Tools game; importing this module registers their ids.

``import virtualtools`` does not import this module (nor gymnasium): it is loaded on its own,
``import virtualtools.envs``, so the core package stays quick to import. See docs/envs.md.
"""

from .cache import ActionCache, action_cache, cache_dir
from .core import ToolsAttemptsEnv, ToolsEnv, ToolsPlacementEnv, make_level_env
from .features import FEATURES, HISTORY_FEATURES, TRAJECTORY_FEATURES, TooManyObjects
from .levels import UnknownLevel, suite_names, template_names
from .registration import all_ids, env_id, generator_ids, level_ids, paper_ids, register_envs
from .vector import ToolsPlacementVecEnv
from .view import EnvError, action_space
from .wrappers import DiscreteAction, MultiDiscreteAction, NormalizedBoxAction

register_envs()

__all__ = [
    "FEATURES",
    "HISTORY_FEATURES",
    "TRAJECTORY_FEATURES",
    "ActionCache",
    "DiscreteAction",
    "EnvError",
    "MultiDiscreteAction",
    "NormalizedBoxAction",
    "TooManyObjects",
    "ToolsAttemptsEnv",
    "ToolsEnv",
    "ToolsPlacementEnv",
    "ToolsPlacementVecEnv",
    "UnknownLevel",
    "action_cache",
    "action_space",
    "all_ids",
    "cache_dir",
    "env_id",
    "generator_ids",
    "level_ids",
    "make_level_env",
    "paper_ids",
    "register_envs",
    "suite_names",
    "template_names",
]
