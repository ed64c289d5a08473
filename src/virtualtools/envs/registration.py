"""Registered ids (done by ``import virtualtools.envs``).

* ``VirtualTools/<Level>-Place-v0`` and ``VirtualTools/<Level>-Attempts-v0`` for every bundled level;
* ``VirtualTools/Gen-<Template>-Attempts-v0`` for every generator template (the instance is
  drawn from the reset seed);
* ``VirtualTools/Level-v0``: a user's level file, ``gymnasium.make("VirtualTools/Level-v0",
  level_path="my.json", mode="attempts" | "place")``.

``gymnasium.make_vec`` of a Place id gives the native batched :class:`ToolsPlacementVecEnv`
unless ``vectorization_mode`` says "sync" or "async".

Versioning rule: an id's ``-vN`` is bumped whenever what an agent sees or how it is scored
changes for that id -- its level file (or a template's version), a game or environment rule
(legality, success, reward, observation layout, attempt limits) or an evaluation split it
belongs to. Results reported against ``-v0`` stay comparable only with ``-v0``. ``VERSIONS``
holds the current version per id stem; bump it there.
"""

from __future__ import annotations

import gymnasium as gym

from . import levels

NAMESPACE = "VirtualTools"
# Current version per id stem ("<Level>-Place", "Gen-<Template>-Attempts", "Level"); absent means 0.
VERSIONS: dict[str, int] = {}
ENTRY = "virtualtools.envs.core"
VECTOR = "virtualtools.envs.vector:ToolsPlacementVecEnv"


def env_id(stem: str) -> str:
    return f"{NAMESPACE}/{stem}-v{VERSIONS.get(stem, 0)}"


def level_ids(mode: str = "both") -> list[str]:
    """The ids of the bundled levels: ``mode`` "place", "attempts" or "both"."""
    kinds = {"place": ["Place"], "attempts": ["Attempts"], "both": ["Place", "Attempts"]}[mode]
    return [env_id(f"{name}-{k}") for name in levels.suite_names() for k in kinds]


def generator_ids() -> list[str]:
    return [env_id(f"Gen-{t}-Attempts") for t in levels.template_names()]


def all_ids() -> list[str]:
    """Every id this package registers."""
    return level_ids() + generator_ids() + [env_id("Level")]


def register_envs() -> None:
    """Register every id (again harmlessly: an id already registered is left as it is)."""
    registry = gym.envs.registration.registry
    specs: list[tuple[str, str, dict, str | None]] = []
    for name in levels.suite_names():
        # make_vec(id, num_envs) of a Place id defaults to the native batched env.
        specs.append((env_id(f"{name}-Place"), f"{ENTRY}:ToolsPlacementEnv", {"level": name}, VECTOR))
        specs.append((env_id(f"{name}-Attempts"), f"{ENTRY}:ToolsAttemptsEnv", {"level": name}, None))
    for t in levels.template_names():
        specs.append((env_id(f"Gen-{t}-Attempts"), f"{ENTRY}:ToolsAttemptsEnv", {"template": t}, None))
    specs.append((env_id("Level"), f"{ENTRY}:make_level_env", {}, None))
    for env_name, entry, kwargs, vector in specs:
        if env_name not in registry:
            gym.register(id=env_name, entry_point=entry, kwargs=kwargs, vector_entry_point=vector)
